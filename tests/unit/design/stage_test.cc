// The maglev stage (Hu & Kim): commutation against the plant's force law (1),
// the horizontal LQR against the paper's poles, the vertical estimator.
#include "controller_client/stage_control.h"
#include "plant_server/stage_plant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hilnet {
namespace {

// At arbitrary in-plane positions and gaps, (i_q, i_d) -> phase currents ->
// force law (1) gives K0 (i_q, i_d) when the controller knows the gap.
TEST(StageCommutation, RoundTripThroughThePlantsForceLaw) {
  const StagePlant plant{StageParams{}};
  const StageModel model;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-0.2, 0.2), gap(-200e-6, 200e-6), cur(-2.0, 2.0);
  for (int n = 0; n < 200; ++n) {
    StateVector x{};
    x[StagePlant::kX] = pos(rng);
    x[StagePlant::kY] = pos(rng);
    x[StagePlant::kZ] = gap(rng);
    x[StagePlant::kPhi] = 5e-3 * gap(rng) / 200e-6;
    x[StagePlant::kTheta] = 1e-3 * gap(rng) / 200e-6;
    x[StagePlant::kPsi] = 1e-3 * gap(rng) / 200e-6;
    for (std::size_t k = 0; k < 3; ++k) {
      const auto& mp = model.motors[k];
      const double s = k < 2 ? x[StagePlant::kY] + mp[0] * x[StagePlant::kPhi] : x[StagePlant::kX] - mp[1] * x[StagePlant::kPhi];
      const double g = model.nominal_gap_m + x[StagePlant::kZ] + mp[1] * x[StagePlant::kTheta] - mp[0] * x[StagePlant::kPsi];
      const double iq = cur(rng), id = cur(rng);
      double abc[3], f_plane, f_z;
      commutate(model, iq, id, s, g, true, abc);
      EXPECT_NEAR(abc[0] + abc[1] + abc[2], 0.0, 1e-12);  // a three-phase star: no zero sequence
      plant.motor_force(k, x, abc, f_plane, f_z);
      EXPECT_NEAR(f_plane, 20.15 * iq, 1e-9 * 20.15 * std::hypot(iq, id)) << n << " motor " << k;
      EXPECT_NEAR(f_z, 20.15 * id, 1e-9 * 20.15 * std::hypot(iq, id)) << n << " motor " << k;
    }
  }
}

TEST(StageCommutation, WithoutGapCompensationTheForceFallsWithTheGap) {
  const StagePlant plant{StageParams{}};
  StateVector x{};
  x[StagePlant::kZ] = 100e-6;  // 0.1 mm higher: exp(-123.25 * 1e-4) = 0.98775
  double abc[3], f_plane, f_z;
  commutate(StageModel{}, 1.0, 0.0, 0.0, StageModel{}.nominal_gap_m, false, abc);
  plant.motor_force(0, x, abc, f_plane, f_z);
  EXPECT_NEAR(f_plane / 20.15, std::exp(-2 * M_PI / 50.98e-3 * 100e-6), 1e-12);
}

StageControlParams shipped() {
  StageControlParams p;
  p.q_vertical = {1e10, 1e9, 1e9, 100, 100, 100, 1e12, 1e11, 1e11};
  p.process_noise_vertical = {1.15e-10, 9.2e-9, 1.6e-8};
  p.measurement_noise_vertical = {1e-16, 1e-14, 1e-14};
  return p;
}

void expect_contains(const std::vector<std::complex<double>>& got, std::complex<double> want, double rel) {
  double nearest = INFINITY;
  for (const auto& g : got) nearest = std::min(nearest, std::abs(g - want));
  EXPECT_LT(nearest, rel * std::abs(want)) << want;
}

TEST(StageDesign, HorizontalLqrHasThePapersPoles) {
  const StageDesign d = design_stage(shipped(), 5000.0);
  for (std::complex<double> p : {std::complex<double>(-74.556, 119.95), {-16.808, 28.034}, {-19.047, 31.430},
                                 {-135.60, 0}, {-31.912, 0}, {-35.685, 0}}) {
    expect_contains(d.horizontal_poles, p, 1e-4);
    expect_contains(d.horizontal_poles, std::conj(p), 1e-4);
  }
}

// The sample rate: the velocity estimator's poles must be well inside what
// 5 kHz resolves (|s| T < 0.5), and the vertical loop stable.
TEST(StageDesign, VerticalLoopAndEstimatorFitTheSampleRate) {
  const StageDesign d = design_stage(shipped(), 5000.0);
  for (const auto& p : d.vertical_poles) EXPECT_LT(p.real(), 0.0) << p;
  double fastest = 0.0;
  for (const auto& p : d.estimator_poles) {
    EXPECT_LT(p.real(), 0.0) << p;
    fastest = std::max(fastest, std::abs(p));
  }
  EXPECT_GT(fastest, 300.0);           // faster than the 345 rad/s bearing mode it must track
  EXPECT_LT(fastest * 2e-4, 0.5);      // and resolved at 5 kHz
}

}  // namespace
}  // namespace hilnet
