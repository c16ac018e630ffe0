// hilnet budget: each source's phase at a frequency, from the bearing's loop model.
#include "deploy/cli/budget_command.h"
#include "run/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace hilnet {
namespace {

TEST(PhaseBudget, SourcesAt100HzAreTheirTextbookPhasesAndAddUpToTheModel) {
  BudgetOptions o;
  o.scenario_path = source_dir() + "/deploy/scenarios/bearing_bode.yaml";
  o.at_hz = 100.0;
  const nlohmann::json b = phase_budget(o);
  auto phase = [&](const std::string& source) {
    for (const auto& s : b["sources"]) {
      if (s["source"] == source) return s["phase_deg"].get<double>();
    }
    ADD_FAILURE() << "no source " << source;
    return 0.0;
  };
  const double deg = 180.0 / std::numbers::pi;
  EXPECT_NEAR(phase("RC anti-alias filter"), -std::atan(100.0 / 670.0) * deg, 1e-9);
  EXPECT_NEAR(phase("current amplifier"), -std::atan(100.0 / 12000.0) * deg, 1e-3);
  EXPECT_NEAR(phase("computation time"), -360.0 * 100.0 * 30e-6, 1e-9);
  EXPECT_NEAR(phase("zero-order hold"), -180.0 * 100.0 * 2e-4, 0.05);  // half a sample, to first order
  EXPECT_DOUBLE_EQ(phase("unmodelled structural mode"), 0.0);            // off by default
  // The parts multiply, so their phases add to the model's total.
  EXPECT_NEAR(b["sum_deg"].get<double>(), b["model_total_deg"].get<double>(), 0.05);
}

}  // namespace
}  // namespace hilnet
