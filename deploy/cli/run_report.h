// Turns a run directory's raw outputs into summary.json, samples.mat and plots.
// Not real-time safe.
#pragma once

#include "analysis/run_metrics.h"
#include "analysis/samples_table.h"
#include "run/scenario.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace hilnet {

struct RunContext {
  double killed_controller_at_s = -1.0;  // plant time of an injected kill, or -1
  double isolated_controller_at_s = -1.0;  // plant time its host's links went down, or -1
  int shm_leftovers = 0;                 // files the run left in /dev/shm
  bool interrupted = false;              // the plant was stopped by a signal before the end
  int dds_domain = -1;                   // the run's DDS domain (-1: in process)
  int controllers_refused = 0;           // unauthorised controllers DDS-Security kept off the command topic
  // What guarded the measurements and commands, as the governance says
  // (security.protection.periodic's names), or empty: the run was not secured.
  std::string periodic_protection;
  // Controllers that died during the run without being told to (killed from
  // outside, crashed): the plant outlives them and the run still reports.
  struct LostController {
    std::string name;
    int exit_code = 0;  // -signal when killed by one
  };
  std::vector<LostController> controllers_lost;
  // The host-stall detector's attribution of misses and trips (real time
  // only; null otherwise): summary.json's "stalls".
  nlohmann::json stalls;
  // Every thread of the plant and the controllers, read once their loops ran
  // (deploy/cli/thread_table.h): summary.json's "threads".
  nlohmann::json threads;
};

// What a run leaves beside summary.json: nothing (a sweep point, a
// bisection step: only the summary is read), samples.csv (a study that reads
// the samples), or samples.csv, samples.mat and the plots (a run people look at).
enum class RunOutputs { kSummary, kCsv, kAll };
const char* to_string(RunOutputs outputs);
// "summary" | "csv" | "all"; throws ConfigError naming the value otherwise.
RunOutputs parse_run_outputs(const std::string& word);

// The samples come from `in_memory` when given (an in-process run that wrote
// no samples.csv), else from out_dir/samples.csv; with kSummary that file is
// removed once read.
nlohmann::json write_run_report(const Scenario& s, const std::string& out_dir, const RunContext& ctx,
                                RunOutputs outputs = RunOutputs::kAll, const SamplesTable* in_memory = nullptr);

}  // namespace hilnet
