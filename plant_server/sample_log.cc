#include "plant_server/sample_log.h"

#include <cstdio>
#include <cstring>
#include <utility>
#include <limits>
#include <stdexcept>

namespace hilnet {

namespace {
std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

// The unit a logged quantity's name ends in (names carry their units:
// "coil1_current_a", "q4_true_m_per_s"); "" when it ends in none of these.
std::string unit_from_name(const std::string& name) {
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_m_per_s", "m/s"}, {"_rad_per_s", "rad/s"}, {"_m", "m"}, {"_rad", "rad"},
      {"_a", "A"},         {"_v", "V"},             {"_n", "N"}, {"_s", "s"}};
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::size_t n = std::strlen(suffix);
    if (name.size() > n && name.compare(name.size() - n, n, suffix) == 0) return unit;
  }
  return "";
}

std::vector<SampleColumnSpec> sample_columns(const PlantModel& model, const PlantDescriptor& d) {
  std::vector<SampleColumnSpec> cols{{"t_s", "s"}};
  for (const auto& m : d.measurements) cols.push_back({"reference_" + m.name + "_" + lower(m.unit), m.unit});
  for (const auto& m : d.measurements) cols.push_back({m.name + "_" + lower(m.unit), m.unit});
  for (const auto& m : d.measurements) cols.push_back({m.name + "_counts", "counts"});
  for (const auto& t : model.truth_names()) cols.push_back({t, unit_from_name(t)});
  for (const auto& c : d.commands) cols.push_back({c.name + "_commanded_" + lower(c.unit), c.unit});
  for (const auto& c : d.commands) cols.push_back({c.name + "_applied_" + lower(c.unit), c.unit});
  // The law's own internals: their units are the law's (docs/extending.md).
  for (std::size_t j = 0; j < kMaxSignals; ++j) cols.push_back({"controller_signal_" + std::to_string(j), ""});
  cols.push_back({"latency_us", "us"});
  cols.push_back({"publish_lag_us", "us"});
  cols.push_back({"safe_state", ""});  // 0 or 1
  cols.push_back({"contact", ""});     // 0 or 1
  // Whose command the actuators held at the sample (0: none yet); the ids'
  // names are in summary.json (controller_ids) and samples.mat.
  cols.push_back({"controller_id", ""});
  return cols;
}

std::vector<std::string> sample_column_names(const PlantModel& model, const PlantDescriptor& d) {
  std::vector<std::string> names;
  for (const auto& c : sample_columns(model, d)) names.push_back(c.name);
  return names;
}

namespace {

// How samples.csv prints a cell.
enum class Cell { kReal, kCount, kMicroseconds, kFlag };

// Every cell of sample k's row, in column order: sink(value, present, how).
// One rule for the CSV and the in-memory columns.
template <typename Sink>
void for_each_cell(const PlantDescriptor& d, const SampleView& r, Sink&& sink) {
  const SampleLayout& l = r.layout();
  const bool answered = r.latency_ns() >= 0;
  sink(r.t_s(), true, Cell::kReal);
  for (std::size_t j = 0; j < l.measurements; ++j) sink(j < l.references ? r.reference(j) : 0.0, answered && j < l.references, Cell::kReal);
  for (std::size_t j = 0; j < l.measurements; ++j) {
    sink((r.counts(j) - d.measurements[j].offset_counts) * d.measurements[j].si_per_count, true, Cell::kReal);
  }
  for (std::size_t j = 0; j < l.measurements; ++j) sink(r.counts(j), true, Cell::kCount);
  for (std::size_t j = 0; j < l.truths; ++j) sink(r.truth(j), true, Cell::kReal);
  for (std::size_t j = 0; j < l.commands; ++j) sink(r.commanded(j), answered, Cell::kReal);
  for (std::size_t j = 0; j < l.commands; ++j) sink(r.applied(j), answered, Cell::kReal);
  for (std::size_t j = 0; j < kMaxSignals; ++j) sink(r.signal(j), answered, Cell::kReal);
  sink(static_cast<double>(r.latency_ns()) * 1e-3, answered, Cell::kMicroseconds);
  sink(static_cast<double>(r.publish_lag_ns()) * 1e-3, true, Cell::kMicroseconds);
  sink((r.flags() & kFlagSafeState) ? 1.0 : 0.0, true, Cell::kFlag);
  sink((r.flags() & kFlagContact) ? 1.0 : 0.0, true, Cell::kFlag);
  sink(static_cast<double>(r.controller_id()), true, Cell::kCount);
}

}  // namespace

void write_samples_csv(const PlantSession& session, const PlantDescriptor& d, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  const auto cols = sample_column_names(session.model(), d);
  for (std::size_t i = 0; i < cols.size(); ++i) std::fprintf(f, "%s%s", i ? "," : "", cols[i].c_str());
  std::fputc('\n', f);
  for (uint64_t k = session.first_logged_sample(); k < session.samples_taken(); ++k) {
    bool first = true;
    for_each_cell(d, session.logged(k), [&](double v, bool present, Cell how) {
      if (!first) std::fputc(',', f);
      first = false;
      if (!present) return;
      switch (how) {
        case Cell::kReal: std::fprintf(f, "%.9g", v); break;
        case Cell::kCount:
        case Cell::kFlag: std::fprintf(f, "%d", static_cast<int>(v)); break;
        case Cell::kMicroseconds: std::fprintf(f, "%.3f", v); break;
      }
    });
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0) throw std::runtime_error("cannot finish writing " + path);
}

SampleColumns sample_columns_in_memory(const PlantSession& session, const PlantDescriptor& d) {
  SampleColumns t{sample_column_names(session.model(), d), {}};
  t.columns.resize(t.names.size());
  const uint64_t rows = session.samples_taken() - session.first_logged_sample();
  for (auto& c : t.columns) c.resize(rows);
  for (uint64_t k = session.first_logged_sample(), row = 0; k < session.samples_taken(); ++k, ++row) {
    std::size_t i = 0;
    for_each_cell(d, session.logged(k), [&](double v, bool present, Cell) {
      t.columns[i++][row] = present ? v : std::numeric_limits<double>::quiet_NaN();
    });
  }
  return t;
}

}  // namespace hilnet
