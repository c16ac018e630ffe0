// The plant's per-sample log written as CSV. Not real-time safe (after the run).
#pragma once

#include "plant_server/plant_session.h"

#include <string>
#include <vector>

namespace hilnet {

// One column of samples.csv: its name and its unit ("" for flags, ids and a
// law's internals).
struct SampleColumnSpec {
  std::string name;
  std::string unit;
};
std::vector<SampleColumnSpec> sample_columns(const PlantModel& model, const PlantDescriptor& d);
// The variables samples.mat holds beside the columns (write_samples_mat): no
// column may be named as one of these.
enum SamplesMatNote { kColumnNames, kColumnUnits, kControllerNames, kControllerIds };
inline constexpr const char* kSamplesMatNotes[] = {"column_names", "column_units", "controller_names", "controller_ids"};
std::vector<std::string> sample_column_names(const PlantModel& model, const PlantDescriptor& d);
// Writes samples.csv: time, reference, measured value in SI and raw counts, true
// state quantities, commanded and applied actuator values, latency per sample,
// the controller whose command was applied.
void write_samples_csv(const PlantSession& session, const PlantDescriptor& d, const std::string& path);

// The same columns kept in memory, for a run that reports without writing
// samples.csv (hilnet run --outputs summary): full precision where the CSV
// rounds to 9 digits, NaN where it leaves a cell empty.
struct SampleColumns {
  std::vector<std::string> names;
  std::vector<HugePageVector<double>> columns;
};
SampleColumns sample_columns_in_memory(const PlantSession& session, const PlantDescriptor& d);

}  // namespace hilnet
