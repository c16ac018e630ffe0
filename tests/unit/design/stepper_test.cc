// The wafer stepper (thesis ch. 7-8): the plant's friction, sensors and floor,
// the cubic reference, the classical design's mapping and the LQG design.
#include "common/reference.h"
#include "controller_client/c2d.h"
#include "controller_client/lqg_control.h"
#include "plant_server/stepper_plant.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hilnet {
namespace {

StepperParams quiet() {
  StepperParams p;
  p.floor.enabled = false;
  return p;
}

// Integrates the plant for duration_s with the forces held, in 0.5 ms samples.
void hold_forces(const StepperPlant& plant, StateVector& x, double f1, double f2, double duration_s, double t0 = 0) {
  ChannelValues held{};
  held[0] = f1;
  held[1] = f2;
  const double T = 5e-4, h = T / plant.substeps();
  const int n = static_cast<int>(std::lround(duration_s / h));
  for (int i = 0; i < n; ++i) plant.integrate(t0 + i * h, h, held, x);
}

TEST(StepperFriction, ForceBelowTenNewtonsLeavesTheCoarseStageExactlyAtRest) {
  const StepperPlant plant(quiet());
  StateVector x{};
  hold_forces(plant, x, 9.0, 0.0, 1.0);
  EXPECT_EQ(x[StepperPlant::kQ3], 0.0);
  EXPECT_EQ(x[StepperPlant::kQ4], 0.0);
  // Actuator force and friction are both internal to base and coarse stage:
  // while it sticks, nothing moves the base either.
  EXPECT_EQ(x[StepperPlant::kQ1], 0.0);
}

TEST(StepperFriction, ForceAboveTenNewtonsSlidesWithTheNetForce) {
  const StepperPlant plant(quiet());
  StateVector x{};
  hold_forces(plant, x, 15.0, 0.0, 0.01);
  // Relative acceleration at the start: (F1 - 10 N) (1/m2 + 1/m1) = 0.11 m/s^2.
  EXPECT_NEAR(x[StepperPlant::kQ4] / 0.01, 5.0 * (1.0 / 50 + 1.0 / 500), 0.002);
}

TEST(StepperFriction, ReversalsAreLocatedWithoutChattering) {
  const StepperPlant plant(quiet());
  StateVector x{};
  ChannelValues held{};
  const double T = 5e-4, h = T / plant.substeps();
  int reversals = 0, last_sign = 0, rest_steps = 0;
  double last_reversal_s = -1, min_gap_s = 1e9;
  for (int i = 0; i < static_cast<int>(2.0 / h); ++i) {
    const double t = i * h;
    held[0] = 30.0 * std::sin(2 * M_PI * t);  // 1 Hz, well above the friction
    plant.integrate(t, h, held, x);
    const double v = x[StepperPlant::kQ4];
    const int sign = v > 0 ? 1 : v < 0 ? -1 : 0;
    rest_steps += sign == 0 ? 1 : 0;
    if (sign != 0 && last_sign != 0 && sign != last_sign) {
      ++reversals;
      if (last_reversal_s >= 0) min_gap_s = std::min(min_gap_s, t - last_reversal_s);
      last_reversal_s = t;
    }
    if (sign != 0) last_sign = sign;
  }
  EXPECT_GE(reversals, 3);  // twice per period over two periods
  EXPECT_LE(reversals, 4);
  EXPECT_GT(min_gap_s, 0.2);  // no sample-to-sample flipping
  EXPECT_GT(rest_steps, 0);   // it sticks while |F1| < 10 N near each reversal
}

// 10 sgn(q4) held over each fixed step, as an explicit fixed-step simulation
// computes it: under 2 N the stage that sticks exactly under the Coulomb model
// never rests; the friction flips every step or two (the thesis's Fig. 8-18)
// and the stage creeps.
TEST(StepperFriction, TheSignModelAtFixedStepsChattersWhereCoulombFrictionSticks) {
  StepperParams p = quiet();
  p.friction.model = StepperFriction::Model::kSign;
  const StepperPlant plant(p);
  StateVector x{};
  ChannelValues held{};
  held[0] = 2.0;
  const double h = 5e-4 / plant.substeps();
  int flips = 0, last_sign = 0, steps = 0;
  for (; steps < static_cast<int>(0.1 / h); ++steps) {
    plant.integrate(steps * h, h, held, x);
    const int sign = x[StepperPlant::kQ4] > 0 ? 1 : x[StepperPlant::kQ4] < 0 ? -1 : 0;
    flips += sign != 0 && last_sign != 0 && sign != last_sign ? 1 : 0;
    if (sign != 0) last_sign = sign;
  }
  EXPECT_GT(flips, steps / 4) << "the friction switches at nearly every step";
  EXPECT_NE(x[StepperPlant::kQ3], 0.0);  // no longer exactly at rest
  EXPECT_LT(std::fabs(x[StepperPlant::kQ4]), 1e-4);  // but held near it on average
}

// viscous_sign adds b q4 against the motion: at 0.1 m/s, with b = 80 N s/m,
// 8 N more on the coarse stage relative to the base than sign gives.
TEST(StepperFriction, TheViscousSignModelAddsItsViscousForce) {
  StepperParams p = quiet();
  p.friction.model = StepperFriction::Model::kSign;
  const StepperPlant sign(p);
  p.friction.model = StepperFriction::Model::kViscousSign;
  p.friction.viscous_n_s_per_m = 80.0;
  const StepperPlant viscous(p);
  StateVector x{}, a{}, b{};
  x[StepperPlant::kQ4] = 0.1;
  ChannelValues held{};
  sign.derivatives(0.0, x, held, a);
  viscous.derivatives(0.0, x, held, b);
  EXPECT_NEAR(a[StepperPlant::kQ4] - b[StepperPlant::kQ4], 8.0 * (1.0 / 50 + 1.0 / 500), 1e-12);
  EXPECT_NEAR(a[StepperPlant::kQ4], -10.0 * (1.0 / 50 + 1.0 / 500), 1e-12);  // sign: 10 N against the motion
}

TEST(StepperSensors, QuantiseAt25And2p5Nanometres) {
  const StepperPlant plant(quiet());
  StateVector x{};
  x[StepperPlant::kQ5] = -1.2346e-6;  // y1 = 1.2346 um
  x[StepperPlant::kQ3] = -0.0123456789;
  std::array<int32_t, kMaxChannels> counts{};
  plant.sense(0.0, x, counts);
  EXPECT_EQ(counts[0], 49);  // 1.2346 um / 25 nm = 49.38
  EXPECT_EQ(counts[1], std::lround((0.0123456789 + 1.2346e-6) / 2.5e-9));  // y2 = -q3 - q5 - q7
  x[StepperPlant::kQ5] = -1e-3;  // beyond the LVDT's +-204.8 um: it saturates
  plant.sense(0.0, x, counts);
  EXPECT_EQ(counts[0], (1 << 13) - 1);
}

TEST(StepperSensors, NoiseIsGaussianWithTheConfiguredSpreadAndRepeatable) {
  StepperParams p = quiet();
  p.interferometer.noise_std_m = 25e-9;
  const StepperPlant plant(p);
  StateVector x{};
  std::array<int32_t, kMaxChannels> a{}, b{};
  double sum2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    plant.sense(k * 5e-4, x, a);
    plant.sense(k * 5e-4, x, b);
    ASSERT_EQ(a[1], b[1]);
    sum2 += std::pow(a[1] * 2.5e-9, 2);
  }
  // Quantisation adds q^2/12 to the variance.
  EXPECT_NEAR(std::sqrt(sum2 / n), std::sqrt(25e-9 * 25e-9 + 2.5e-9 * 2.5e-9 / 12), 1e-9);
}

TEST(StepperFloor, VibrationIsThe71Sum) {
  const StepperPlant plant(StepperParams{});
  EXPECT_DOUBLE_EQ(plant.floor_acceleration_m_per_s2(0.0), 3e-7 + 1e-4);
  EXPECT_NEAR(plant.floor_acceleration_m_per_s2(M_PI / 40), 3e-7 * std::cos(M_PI / 40), 1e-15);
}

TEST(StepperPlantLimits, Y1BeyondTwoHundredMicronsIsReported) {
  const StepperPlant plant(quiet());
  StateVector x{};
  x[StepperPlant::kQ5] = 199e-6;
  EXPECT_FALSE(plant.constrain(x));
  x[StepperPlant::kQ5] = -200e-6;
  EXPECT_TRUE(plant.constrain(x));
  ChannelValues cmd{}, held{}, applied{};
  cmd[0] = 250;
  cmd[1] = -60;
  EXPECT_TRUE(plant.actuate(cmd, held, applied).clamped);
  EXPECT_EQ(applied[0], 200);
  EXPECT_EQ(applied[1], -50);
}

TEST(CubicReference, ReachesTheStepAtTheRiseTimeWithOneAccelerationJump) {
  ReferenceSettings r;
  r.kind = ReferenceSettings::Kind::kCubicSteps;
  r.start_s = 0.1;
  const double k = 0.01 / std::pow(0.25, 3);
  EXPECT_DOUBLE_EQ(reference_at(r, 0.05), 0.0);
  EXPECT_NEAR(reference_at(r, 0.1 + 0.25), 0.01, 1e-15);
  EXPECT_NEAR(reference_at(r, 0.1 + 0.125), k * std::pow(0.125, 3), 1e-15);
  EXPECT_NEAR(reference_at(r, 0.1 + 0.5), 0.02, 1e-15);
  EXPECT_NEAR(reference_state_at(r, 0.1 + 0.25 - 1e-9).acceleration_m_per_s2, 6 * k * 0.25, 1e-6);
  EXPECT_NEAR(reference_state_at(r, 0.1 + 0.25 + 1e-9).acceleration_m_per_s2, -6 * k * 0.25, 1e-6);
  EXPECT_NEAR(reference_state_at(r, 0.1 + 0.25).velocity_m_per_s, 3 * k * 0.25 * 0.25, 1e-9);
  // The second step goes back down, the third up again.
  EXPECT_NEAR(reference_at(r, 1.1 + 0.5), 0.0, 1e-15);
  EXPECT_NEAR(reference_at(r, 2.1 + 0.25), 0.01, 1e-15);
  r.exposure_delay_s = 0.1;
  const auto w = exposure_windows(r);
  ASSERT_EQ(w.size(), 4u);
  EXPECT_DOUBLE_EQ(w[1].start_s, 0.1 + 1.0 + 0.5 + 0.1);
  EXPECT_DOUBLE_EQ(w[1].end_s, w[1].start_s + 0.5);
  // The other placement: the last exposure_s before the next step.
  r.exposure_window = ReferenceSettings::ExposureWindow::kBeforeNextStep;
  const auto late = exposure_windows(r);
  ASSERT_EQ(late.size(), 4u);
  EXPECT_DOUBLE_EQ(late[1].end_s, 0.1 + 2 * 1.0);
  EXPECT_DOUBLE_EQ(late[1].start_s, late[1].end_s - 0.5);
}

// (7.32) factor by factor by pole-zero matching at 2 kHz gives (7.38)-(7.39).
TEST(StepperClassical, MatchedLeadAndLagAre738And739) {
  const double T = 5e-4, tau = 1.05e-2, alpha = 0.1, gamma = 0.00667, Kc = 3843250;
  const design::TransferFunction lead = design::c2d_matched({{tau, 1}, {alpha * tau, 1}}, T);
  // Normalised to unit DC gain, as the lead in the feedback path is.
  EXPECT_NEAR(lead.num[0] / lead.den[0], 8.153, 0.01);
  EXPECT_NEAR(lead.num[1] / lead.den[0], -7.775, 0.01);
  // e^(-952.4 T) = 0.62115; the thesis's table prints 0.622 and (7.38) 0.6223.
  EXPECT_NEAR(lead.den[1] / lead.den[0], -0.6223, 2e-3);
  const design::TransferFunction lag = design::c2d_matched({{Kc * gamma, Kc}, {1, 0}}, T);
  EXPECT_NEAR(lag.num[0] / 2.651e4, 1.0, 0.005);
  EXPECT_NEAR(lag.num[1] / -2.459e4, 1.0, 0.005);
  EXPECT_DOUBLE_EQ(lag.den[1] / lag.den[0], -1.0);
}

LqgParams thesis_lqg() {
  LqgParams p;
  p.q_diag = {0, 0, 1e12, 0, 1e14, 0, 1e18, 0, 1e20};
  p.r_diag = {2, 1.2};
  p.lambda = {{2.5e-10, -1.25e-7}, {1e-6, -5e-4}, {-2.75e-9, 3.3e-11}, {-1.1e-5, -2e-7},
              {2.5e-9, 0},         {1e-5, 0},     {6e-13, 0},          {3.6e-9, 0}};
  p.qe_diag = {100, 1};
  p.re_diag = {5.2e-13, 5.2e-15};
  return p;
}

TEST(StepperLqg, ThesisWeightsGiveAStableRegulatorAndEstimator) {
  for (bool measured : {false, true}) {
    LqgParams p = thesis_lqg();
    p.integrate_measured_output = measured;
    const LqgDesign d = design_lqg(p, 2000.0);
    ASSERT_EQ(d.K.rows(), 2);
    ASSERT_EQ(d.K.cols(), 9);
    for (const auto& z : d.regulator_poles) EXPECT_LT(std::abs(z), 1.0) << z;
    for (const auto& z : d.estimator_poles) EXPECT_LT(std::abs(z), 1.0) << z;
  }
}

TEST(StepperLqg, BadWeightsAreNamed) {
  LqgParams p = thesis_lqg();
  p.r_diag = {2};
  EXPECT_THROW(design_lqg(p, 2000.0), std::invalid_argument);
  p = thesis_lqg();
  p.r_diag = {2, -1};
  EXPECT_THROW(design_lqg(p, 2000.0), std::invalid_argument);
}

}  // namespace
}  // namespace hilnet
