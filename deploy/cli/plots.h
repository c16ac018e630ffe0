// PNG plots of a run, drawn by gnuplot from samples.csv. Not real-time safe.
#pragma once

#include "deploy/cli/samples_table.h"

#include <nlohmann/json.hpp>

#include <string>

namespace hilnet {

// Writes step_response.png, latency_histogram.png and currents.png; returns their
// file names (empty when gnuplot is missing, with a warning on stderr).
nlohmann::json write_plots(const SamplesTable& t, const std::string& out_dir);

}  // namespace hilnet
