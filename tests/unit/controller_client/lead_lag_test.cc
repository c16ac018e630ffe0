// The lead-lag as Fig. 3-5: its transfer function, anti-windup and bumpless start.
#include "controller_client/lead_lag.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hilnet {
namespace {

// Impulse response of K (z - a)(z - b) / ((z - 1)(z - c)) by its difference equation.
std::vector<double> reference_impulse(double K, double a, double b, double c, int n) {
  // u[k] = (1 + c) u[k-1] - c u[k-2] + K (e[k] - (a + b) e[k-1] + a b e[k-2])
  std::vector<double> e(n, 0.0), u(n, 0.0);
  e[0] = 1.0;
  for (int k = 0; k < n; ++k) {
    const double em1 = k >= 1 ? e[k - 1] : 0, em2 = k >= 2 ? e[k - 2] : 0;
    const double um1 = k >= 1 ? u[k - 1] : 0, um2 = k >= 2 ? u[k - 2] : 0;
    u[k] = (1 + c) * um1 - c * um2 + K * (e[k] - (a + b) * em1 + a * b * em2);
  }
  return u;
}

TEST(LeadLag, LoopTransferEquals312) {
  const LeadLagParams p;  // (3.12)
  LeadLag ll(p);
  // With r = 0 the output is -C(z) y: lead and lag are linear, so their order
  // does not change the loop transfer.
  const auto expected = reference_impulse(p.gain, p.lag_zero, p.lead_zero, p.lead_pole, 200);
  const double amplitude = 1e-3;  // small: no clamping
  for (int k = 0; k < 200; ++k) {
    const double u = ll.step(0.0, k == 0 ? amplitude : 0.0);
    EXPECT_NEAR(u, -amplitude * expected[k], 1e-12) << "k=" << k;
  }
}

TEST(LeadLag, LeadHasUnitDcGain) {
  LeadLag ll(LeadLagParams{});
  EXPECT_NEAR(ll.lead_gain() * (1 - 0.965508) / (1 - 0.481909), 1.0, 1e-12);
  EXPECT_NEAR(ll.lag_gain() * ll.lead_gain(), 25.0, 1e-12);
}

TEST(LeadLag, IntegralAndOutputClampAtDacRange) {
  LeadLag ll(LeadLagParams{});
  double u = 0;
  for (int k = 0; k < 5000; ++k) u = ll.step(1.0, 0.0);  // persistent error
  EXPECT_DOUBLE_EQ(u, 10.0);
  EXPECT_DOUBLE_EQ(ll.integral(), 10.0);
  // Anti-windup: once the error reverses, the output leaves the limit at once
  // instead of unwinding a huge integral.
  const double first = ll.step(-0.2, 0.0);
  EXPECT_LT(first, 10.0);
}

TEST(LeadLag, BumplessStartGivesTheAppliedOutput) {
  LeadLag ll(LeadLagParams{});
  ll.initialize_bumpless(0.3, 0.25, 1.7);
  EXPECT_NEAR(ll.step(0.3, 0.25), 1.7, 1e-12);
}

// A 40 Hz sine at 5 kHz on the measurement, as in the swap scenarios.
double sine_v(int k) { return 0.2 * std::sin(2 * M_PI * 40.0 * k / 5000.0); }

TEST(LeadLag, ShiftingTheOutputFollowsAnotherControllersHistory) {
  // A shadow with the same parameters computes the owner's lead from the same
  // measurements; told each sample how far the owner's output was from its
  // own, it ends with the owner's state and continues with its outputs.
  LeadLag owner(LeadLagParams{}), shadow(LeadLagParams{});
  for (int k = 0; k < 300; ++k) owner.step(0.0, sine_v(k));  // the owner ran before the shadow started
  for (int k = 300; k < 400; ++k) {
    const double applied = owner.step(0.0, sine_v(k));
    shadow.shift_output(applied - shadow.step(0.0, sine_v(k)));
  }
  for (int k = 400; k < 500; ++k) EXPECT_NEAR(shadow.step(0.0, sine_v(k)), owner.step(0.0, sine_v(k)), 1e-12) << k;
}

TEST(LeadLag, NewParametersContinueTheOldState) {
  LeadLagParams p;
  LeadLag old_gain(p), same(p);
  for (int k = 0; k < 300; ++k) old_gain.step(0.05, sine_v(k));
  ASSERT_TRUE(same.continue_from(old_gain));
  p.gain = 30;
  LeadLag new_gain(p);
  ASSERT_TRUE(new_gain.continue_from(old_gain));
  const double integral = old_gain.integral();
  const double u_old = old_gain.step(0.05, sine_v(300));
  EXPECT_NEAR(same.step(0.05, sine_v(300)), u_old, 1e-12);
  // The new gain scales the proportional part of this sample's error; the
  // integral carries on (plus the last error at the new integral gain).
  const double u_new = new_gain.step(0.05, sine_v(300));
  EXPECT_NEAR(u_new - new_gain.integral(), (u_old - old_gain.integral()) * 30.0 / 25.0, 1e-12);
  EXPECT_NEAR(new_gain.integral() - integral, (old_gain.integral() - integral) * 30.0 / 25.0, 1e-12);
}

TEST(LeadLag, RejectsUnstablePoles) {
  LeadLagParams p;
  p.lead_pole = 1.2;
  EXPECT_THROW(LeadLag{p}, std::invalid_argument);
  p = LeadLagParams{};
  p.output_limit = 0;
  EXPECT_THROW(LeadLag{p}, std::invalid_argument);
}

}  // namespace
}  // namespace hilnet

#include "common/reference.h"

namespace hilnet {
namespace {

TEST(Reference, StepAndSine) {
  ReferenceSettings step;
  step.initial_m = 1e-6;
  step.final_m = 26e-6;
  step.step_time_s = 0.5;
  EXPECT_DOUBLE_EQ(reference_at(step, 0.4999), 1e-6);
  EXPECT_DOUBLE_EQ(reference_at(step, 0.5), 26e-6);
  ReferenceSettings sine;
  sine.kind = ReferenceSettings::Kind::kSine;
  sine.offset_m = 0;
  sine.amplitude_m = 50e-6;
  sine.frequency_hz = 40;
  sine.start_s = 0.1;
  EXPECT_DOUBLE_EQ(reference_at(sine, 0.05), 0.0);
  EXPECT_NEAR(reference_at(sine, 0.1 + 1.0 / 160.0), 50e-6, 1e-15);  // a quarter period in
  EXPECT_NEAR(reference_at(sine, 0.1 + 3.0 / 160.0), -50e-6, 1e-15);
}

}  // namespace
}  // namespace hilnet
