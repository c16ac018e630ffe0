// `hilnet run`: one scenario, start to report. Not real-time safe.
#pragma once

#include "deploy/cli/run_report.h"
#include "run/scenario.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

struct RunOptions {
  std::string scenario_path;
  std::vector<std::string> overrides;
  std::string out_dir;
  bool quiet = false;
  RunOutputs outputs = RunOutputs::kAll;
  // "[ADDR:]PORT": a live scope on the run while it lasts (hilnet scope);
  // empty: none.
  std::string scope = {};
  // One progress line on stdout while a real-time or lockstep run over DDS
  // goes (hilnet run sets it when stdout is a terminal).
  bool progress = false;
};

// Validates the scenario (throws ConfigError before anything starts), runs it
// and returns the summary. Throws std::runtime_error when a process fails.
nlohmann::json run_scenario(const RunOptions& options);

// Fail closed: with security on, every identity the scenario runs (the plant,
// each controller) must have its files in dir, signed by its CA, and the
// governance must give the measurements and commands one of hilnet's
// protection kinds, the one the scenario names if it names one. Returns that
// kind; throws ConfigError naming the first missing or unverifiable file, or
// the disagreement.
SecuritySettings::Protection verify_security_dir(const Scenario& s, const std::string& dir);

// Where hilnet, plant_server and controller_client are (HILNET_BIN_DIR, or beside this executable).
std::string binary_dir();

std::string human_summary(const nlohmann::json& summary, const std::string& out_dir);

}  // namespace hilnet
