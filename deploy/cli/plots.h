// PNG plots of a run, drawn by gnuplot from samples.csv. Not real-time safe.
#pragma once

#include "analysis/samples_table.h"
#include "run/scenario.h"

#include <nlohmann/json.hpp>

#include <string>

namespace hilnet {

// Writes the plant's plots (bearing: position, step response, currents;
// stepper: stepper_plots; stage: stage_plots; a plugin plant: every
// measured channel with its reference, every command) and the latency
// histograms; returns their file names (empty when gnuplot is missing, with
// a warning on stderr).
nlohmann::json write_plots(const SamplesTable& t, const std::string& out_dir, const Scenario& s);

// Runs gnuplot on a script, its errors into log_path; false (with a warning
// on stderr naming the log) when it fails or is missing.
bool run_gnuplot(const std::string& script_path, const std::string& log_path);

}  // namespace hilnet
