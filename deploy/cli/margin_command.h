// hilnet margin SCENARIO --param KEY[=LO:HI] --out FILE.json: the largest
// value of one parameter (an added delay, a jitter) before the loop goes
// unstable, by bisection over child runs. Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

struct MarginOptions {
  std::string scenario_path;
  std::string param;                    // KEY, or KEY=LO:HI to give the bracket
  std::vector<std::string> overrides;   // --set, for every run
  double tolerance = 0.01;              // stop when the bracket is this fraction of its top
  std::string out_path;
};

// A run is unstable when the target touched a pole face, the watchdog
// tripped, or the error still grows at the end (metrics.error_growth > 1
// with metrics.final_error_peak_m above 1 um, clear of the A/D's noise).
// Returns {"param", "critical_value", "tolerance", "stable_below", "unstable_at",
// "runs": [...]} and, for a link delay on a bearing with a linear controller,
// the model's prediction (model_critical_value, from its delay margin).
nlohmann::json run_margin(const MarginOptions& o);

}  // namespace hilnet
