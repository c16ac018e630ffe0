// hilnet budget SCENARIO: where the bearing loop's phase goes at the crossover
// (or at a chosen frequency), source by source, from the model, next to what a
// run measured. The question the thesis left open (ch. 3, Fig. 3-7): how much
// of the phase its model lacked do the RC filter, the ZOH and the ISR's
// computation time account for? Not real-time safe.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hilnet {

struct BudgetOptions {
  std::string scenario_path;
  std::vector<std::string> overrides;
  std::string run_dir;      // a run of the scenario with a stepped sine (bode.json): the measured total
  double at_hz = 0.0;       // 0: the model's crossover
  std::string out_path;     // optional JSON
};

// {"f_hz", "sources": [{"source", "phase_deg", "approximation_deg"}], "sum_deg",
//  "model_total_deg", "measured_total_deg" (with a run), "unexplained_deg"}:
// phases relative to the ideal loop C(z) x (mechanics and probe, continuous).
nlohmann::json phase_budget(const BudgetOptions& o);
std::string human_budget(const nlohmann::json& b);

}  // namespace hilnet
