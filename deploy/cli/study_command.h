// Studies: one command that runs a thesis experiment's many runs and reports
// them together (a scenario file whose top key is `study:`). Not real-time safe.
//
//   operating_points  25 um steps from a range of start positions, per controller
//                     (thesis Figs. 3-11, 4-6): metrics.points, *_unstable_from_m
//   sine_mass         a sine with weights added to the target, per controller
//                     (Figs. 3-12, 4-7, 5-8, 5-14, 5-16): metrics.controllers
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

bool is_study_file(const std::string& path);

// Validates the study file and every run it would make; returns the number of runs.
std::size_t check_study(const std::string& path, const std::vector<std::string>& overrides);

// Runs every run of the study (each through run_scenario, with `overrides`
// applied to all of them, e.g. mode=realtime) and writes DIR/summary.json,
// DIR/study.csv, a plot, and each run in DIR/runs/<label>/.
nlohmann::json run_study(const std::string& path, const std::vector<std::string>& overrides, const std::string& out_dir);

std::string human_study_summary(const nlohmann::json& summary, const std::string& out_dir);

}  // namespace hilnet
