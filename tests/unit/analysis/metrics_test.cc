// Step metrics against a response whose numbers are known in closed form.
#include "analysis/run_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hilnet {
namespace {

TEST(StepMetrics, SecondOrderUnderdamped) {
  // y = 1 - e^(-zeta wn t)(cos wd t + zeta/sqrt(1-zeta^2) sin wd t), step of 1 at t = 0.1.
  const double zeta = 0.5, wn = 100.0, wd = wn * std::sqrt(1 - zeta * zeta), T = 1e-5;
  std::vector<double> t, y;
  for (int k = 0; k < 100000; ++k) {
    const double tk = k * T, s = tk - 0.1;
    t.push_back(tk);
    y.push_back(s < 0 ? 0 : 1 - std::exp(-zeta * wn * s) * (std::cos(wd * s) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * s)));
  }
  ReferenceSettings r;
  r.initial_m = 0;
  r.final_m = 1;
  r.step_time_s = 0.1;
  const StepMetrics m = step_metrics(t, y, r);
  const double overshoot = 100 * std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta));  // 16.3 %
  EXPECT_NEAR(*m.overshoot_pct, overshoot, 0.01);
  EXPECT_NEAR(*m.rise_time_s, 0.01639, 2e-4);  // 10-90 % for zeta = 0.5, wn = 100
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_GT(*m.settling_time_s, 0.06);          // ~4/(zeta wn) = 0.08 s, envelope bound
  EXPECT_LT(*m.settling_time_s, 0.085);
  EXPECT_NEAR(*m.steady_state_error_m, 0.0, 1e-6);
}

TEST(StepMetrics, NeverSettlingHasNoSettlingTime) {
  std::vector<double> t{0, 0.1, 0.2, 0.3}, y{0, 0, 0.5, 0.5};
  ReferenceSettings r;
  r.final_m = 1;
  r.step_time_s = 0.1;
  EXPECT_FALSE(step_metrics(t, y, r).settling_time_s.has_value());
}

TEST(Percentiles, Nearest) {
  std::vector<double> v;
  for (int i = 1; i <= 1000; ++i) v.push_back(i);
  v.push_back(std::nan(""));
  const Percentiles p = percentiles(v);
  EXPECT_EQ(p.count, 1000u);
  EXPECT_DOUBLE_EQ(p.p50, 500);
  EXPECT_DOUBLE_EQ(p.p99, 990);
  EXPECT_DOUBLE_EQ(p.p999, 999);
  EXPECT_DOUBLE_EQ(p.max, 1000);
}

}  // namespace
}  // namespace hilnet
