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

// Runs gnuplot on a script in the script's own directory, its errors into
// log_path; false (with a warning on stderr naming the log) when it fails or
// is missing. A script names its files relative to that directory, so no
// path from outside (--out) is ever part of one: gnuplot reads a file name
// that begins with '<' as a shell command, writes into '|...' as one, and a
// quote or a newline in a path would end the string it stands in.
bool run_gnuplot(const std::string& script_path, const std::string& log_path);

// Text from outside (a channel's name, a sweep's key) as a gnuplot string
// literal: single-quoted, a quote doubled, control characters as '?'.
std::string gnuplot_text(const std::string& text);

}  // namespace hilnet
