// hilnet sweep and hilnet margin: many runs of one scenario with parameters
// varied, each a child `hilnet run` in its own directory. Not real-time safe.
#pragma once

#include "deploy/cli/run_report.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

// KEY=START:STEP:STOP (inclusive), or KEY=V1,V2,... for a list.
struct SweepParam {
  std::string key;
  std::vector<double> values;
};
SweepParam parse_sweep_param(const std::string& text);

struct SweepOptions {
  std::string scenario_path;
  std::vector<std::string> params;      // KEY=START:STEP:STOP
  std::vector<std::string> overrides;   // --set, for every run
  std::vector<std::string> plot;        // metrics to plot against the first parameter (default: all of metrics.*)
  std::string out_dir;
  int jobs = 0;                         // 0: as the cores allow
  RunOutputs outputs = RunOutputs::kSummary;  // what each point leaves beside its summary.json
};

// Runs the grid, writes sweep.csv (a row per run: the parameters and every
// scalar of its summary), sweep.json and sweep_<metric>.png. Returns sweep.json.
nlohmann::json run_sweep(const SweepOptions& o);

// One child `hilnet run SCENARIO --set ... --out DIR`; its summary.json.
// Throws naming the log when the run fails.
nlohmann::json run_child(const std::string& scenario_path, const std::vector<std::string>& sets, const std::string& out_dir,
                         RunOutputs outputs = RunOutputs::kSummary);

// A parameter value as --set writes it (12 significant digits, no trailing zeros).
std::string param_value_text(double v);

// Every scalar of a summary, flattened with dots (latency_us.p50, metrics.x).
std::vector<std::pair<std::string, nlohmann::json>> scalar_fields(const nlohmann::json& summary);

}  // namespace hilnet
