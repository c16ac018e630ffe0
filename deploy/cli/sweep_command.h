// hilnet sweep and hilnet margin: many runs of one scenario with parameters
// varied, each a child `hilnet run` in its own directory. Not real-time safe.
#pragma once

#include "deploy/cli/run_report.h"
#include "run/scenario.h"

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

constexpr std::size_t kMaxSweepPoints = 10000;

// A sweep's runs before any runs: the grid (last parameter fastest), each
// point's --set list and run directory (runs/NNNN under the sweep's).
// Written as sweep_plan.json, which an array job and --gather read.
struct SweepPlan {
  std::string scenario_path;  // absolute
  std::vector<SweepParam> params;
  std::vector<std::vector<double>> grid;
  std::vector<std::vector<std::string>> sets;
  std::vector<std::string> run_dirs;
  std::vector<std::string> plot;
  RunOutputs outputs = RunOutputs::kSummary;
  RunMode mode = RunMode::kRealtime;
};
// Validates every point's scenario first: a bad key or value fails here.
SweepPlan plan_sweep(const SweepOptions& o);
nlohmann::json plan_json(const SweepPlan& plan);
// Throws ConfigError naming the file and what is wrong with it.
SweepPlan read_sweep_plan(const std::string& dir);

// Runs the grid here, writes sweep_plan.json, sweep.csv (a row per run: the
// parameters and every scalar of its summary), sweep.json and
// sweep_<metric>.png. Returns sweep.json.
nlohmann::json run_sweep(const SweepOptions& o);
// hilnet sweep --gather DIR: the same files from runs made elsewhere (an
// array job); a point without a summary is a failed run.
nlohmann::json gather_sweep(const std::string& dir);
nlohmann::json write_sweep_results(const SweepPlan& plan, const std::string& out_dir,
                                   const std::vector<nlohmann::json>& summaries, const std::vector<std::string>& errors,
                                   const nlohmann::json& extra);

// One child `hilnet run SCENARIO --set ... --out DIR`; its summary.json.
// Throws naming the log when the run fails.
nlohmann::json run_child(const std::string& scenario_path, const std::vector<std::string>& sets, const std::string& out_dir,
                         RunOutputs outputs = RunOutputs::kSummary);

// A parameter value as --set writes it (12 significant digits, no trailing zeros).
std::string param_value_text(double v);

// Every scalar of a summary, flattened with dots (latency_us.p50, metrics.x).
std::vector<std::pair<std::string, nlohmann::json>> scalar_fields(const nlohmann::json& summary);

}  // namespace hilnet
