// Turns a run directory's raw outputs into summary.json, samples.mat and plots.
// Not real-time safe.
#pragma once

#include "controller_client/reference.h"
#include "deploy/cli/scenario.h"
#include "deploy/cli/samples_table.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace hilnet {

struct StepMetrics {
  std::optional<double> overshoot_pct;
  std::optional<double> rise_time_s;       // 10 % to 90 % of the step
  std::optional<double> settling_time_s;   // into the 2 % band and staying there
  std::optional<double> steady_state_error_m;
};

// Step metrics of y(t) for a step reference; empty fields where they do not apply.
StepMetrics step_metrics(const std::vector<double>& t, const std::vector<double>& y, const ReferenceSettings& r,
                         double band_fraction = 0.02);

struct Percentiles {
  double p50 = 0, p90 = 0, p99 = 0, p999 = 0, max = 0;
  std::size_t count = 0;
};
Percentiles percentiles(std::vector<double> values);  // NaNs are ignored

struct RunContext {
  double killed_controller_at_s = -1.0;  // plant time of an injected kill, or -1
  double isolated_controller_at_s = -1.0;  // plant time its host's links went down, or -1
  int shm_leftovers = 0;                 // files the run left in /dev/shm
  bool interrupted = false;              // the plant was stopped by a signal before the end
  int dds_domain = -1;                   // the run's DDS domain (-1: in process)
  int controllers_refused = 0;           // unauthorised controllers DDS-Security kept off the command topic
  // Controllers that died during the run without being told to (killed from
  // outside, crashed): the plant outlives them and the run still reports.
  struct LostController {
    std::string name;
    int exit_code = 0;  // -signal when killed by one
  };
  std::vector<LostController> controllers_lost;
};

nlohmann::json write_run_report(const Scenario& s, const std::string& out_dir, const RunContext& ctx);

}  // namespace hilnet
