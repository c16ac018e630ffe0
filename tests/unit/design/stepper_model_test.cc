// The wafer stepper's linear model (thesis (7.14)-(7.16)), as the controller
// designs with it (controller_client/stepper_model.h) and as the emulator
// linearises itself (friction left out), checked against SPEC.md §2: the
// continuous eigenvalues, the denominator of (7.19), and the ZOH eigenvalues
// at 2 kHz (8.5).
#include "controller_client/c2d.h"
#include "controller_client/lqr.h"
#include "controller_client/stepper_model.h"
#include "plant_server/linearize.h"
#include "plant_server/stepper_plant.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hilnet::design {
namespace {

using hilnet::linearize_at_operating_point;
using hilnet::StepperParams;
using hilnet::StepperPlant;

using Eigen::MatrixXd;

// The A matrix both sides use: the controller's design model (what
// stepper_lqg and the classical design are computed from) and the emulated
// plant's own linearisation. The tests below hold each to the thesis's numbers.
MatrixXd design_A() { return stepper_state_space(StepperMechanics{}).A; }
// Without Coulomb friction, which has no derivative at rest: as (7.14) and
// `hilnet model stepper` leave it out.
MatrixXd emulator_A() {
  StepperParams p;
  p.friction.coulomb_n = 0.0;
  return linearize_at_operating_point(StepperPlant(p)).A;
}

void expect_contains(const std::vector<std::complex<double>>& got, std::complex<double> want, double tol) {
  double nearest = INFINITY;
  for (const auto& g : got) nearest = std::min(nearest, std::abs(g - want));
  EXPECT_LT(nearest, tol) << want;
}

TEST(StepperModel, ContinuousEigenvalues) {
  for (const auto& [who, A] : {std::pair{"design model", design_A()}, std::pair{"emulator", emulator_A()}}) {
    SCOPED_TRACE(who);
    ASSERT_EQ(A.rows(), 8);
    const auto e = eigenvalues(A);
    for (std::complex<double> want : {std::complex<double>(-105.25, 1220.23), {-105.25, -1220.23}, {-0.65, 11.38},
                                      {-0.65, -11.38}, {-0.8, 4.17}, {-0.8, -4.17}, {0, 0}}) {
      expect_contains(e, want, 0.01);
    }
  }
}

TEST(StepperModel, DenominatorOf719) {
  // s^8 + 213.4 s^7 + 1.5008e6 s^6 + 4.3818e6 s^5 + 2.2517e8 s^4 + 3.4759e8 s^3 + 3.51e9 s^2
  const std::vector<double> printed{1, 213.4, 1.5008e6, 4.3818e6, 2.2517e8, 3.4759e8, 3.51e9, 0, 0};
  for (const auto& [who, A] : {std::pair{"design model", design_A()}, std::pair{"emulator", emulator_A()}}) {
    SCOPED_TRACE(who);
    const auto p = poly(eigenvalues(A));
    ASSERT_EQ(p.size(), printed.size());
    for (std::size_t i = 0; i < 7; ++i) EXPECT_NEAR(p[i] / printed[i], 1.0, 5e-4) << "s^" << 8 - i;
    EXPECT_NEAR(p[7], 0.0, 1e-3 * printed[6]);
    EXPECT_NEAR(p[8], 0.0, 1e-3 * printed[6]);
  }
}

TEST(StepperModel, ZohAt2kHzGivesTheEigenvalues85) {
  const StateSpace d = c2d_zoh({design_A(), MatrixXd::Zero(8, 1), MatrixXd::Zero(1, 8), MatrixXd::Zero(1, 1), 0.0}, 5e-4);
  const auto e = eigenvalues(d.A);
  for (std::complex<double> want : {std::complex<double>(1, 0), {0.9996, 0.0020824}, {0.9996, -0.0020824},
                                    {0.77757, 0.54359}, {0.77757, -0.54359}, {0.99966, 0.0056896},
                                    {0.99966, -0.0056896}}) {
    expect_contains(e, want, 1e-4);
  }
}

}  // namespace
}  // namespace hilnet::design
