// The wafer stepper's linear model (thesis (7.14)-(7.16)) entered as printed,
// with the kinematic rows the text extraction dropped (q1' = q2, q3' = q4,
// q5' = q6, q7' = q8), checked against SPEC.md §2: the continuous eigenvalues,
// the denominator of (7.19), and the ZOH eigenvalues at 2 kHz (8.5).
#include "controller_client/c2d.h"
#include "controller_client/lqr.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hilnet::design {
namespace {

using Eigen::MatrixXd;

MatrixXd stepper_A() {
  const double m1 = 500, m2 = 50, m3 = 10, m4 = 5, k1 = 9000, b1 = 800, k3 = 1500, b3 = 15, k4 = 5e6, b4 = 700;
  MatrixXd A = MatrixXd::Zero(8, 8);
  A(0, 1) = A(2, 3) = A(4, 5) = A(6, 7) = 1.0;
  A(1, 0) = -k1 / m1;
  A(1, 1) = -b1 / m1;
  A(3, 0) = k1 / m1;
  A(3, 1) = b1 / m1;
  A(3, 4) = k3 / m2;
  A(3, 5) = b3 / m2;
  A(5, 4) = -k3 * (1 / m3 + 1 / m2);
  A(5, 5) = -b3 * (1 / m3 + 1 / m2);
  A(5, 6) = k4 / m3;
  A(5, 7) = b4 / m3;
  A(7, 4) = k3 / m3;
  A(7, 5) = b3 / m3;
  A(7, 6) = -k4 * (1 / m4 + 1 / m3);
  A(7, 7) = -b4 * (1 / m4 + 1 / m3);
  return A;
}

void expect_contains(const std::vector<std::complex<double>>& got, std::complex<double> want, double tol) {
  double nearest = INFINITY;
  for (const auto& g : got) nearest = std::min(nearest, std::abs(g - want));
  EXPECT_LT(nearest, tol) << want;
}

TEST(StepperModel, ContinuousEigenvalues) {
  const auto e = eigenvalues(stepper_A());
  for (std::complex<double> want : {std::complex<double>(-105.25, 1220.23), {-105.25, -1220.23}, {-0.65, 11.38},
                                    {-0.65, -11.38}, {-0.8, 4.17}, {-0.8, -4.17}, {0, 0}}) {
    expect_contains(e, want, 0.01);
  }
}

TEST(StepperModel, DenominatorOf719) {
  // s^8 + 213.4 s^7 + 1.5008e6 s^6 + 4.3818e6 s^5 + 2.2517e8 s^4 + 3.4759e8 s^3 + 3.51e9 s^2
  const std::vector<double> printed{1, 213.4, 1.5008e6, 4.3818e6, 2.2517e8, 3.4759e8, 3.51e9, 0, 0};
  const auto p = poly(eigenvalues(stepper_A()));
  ASSERT_EQ(p.size(), printed.size());
  for (std::size_t i = 0; i < 7; ++i) EXPECT_NEAR(p[i] / printed[i], 1.0, 5e-4) << "s^" << 8 - i;
  EXPECT_NEAR(p[7], 0.0, 1e-3 * printed[6]);
  EXPECT_NEAR(p[8], 0.0, 1e-3 * printed[6]);
}

TEST(StepperModel, ZohAt2kHzGivesTheEigenvalues85) {
  const StateSpace d = c2d_zoh({stepper_A(), MatrixXd::Zero(8, 1), MatrixXd::Zero(1, 8), MatrixXd::Zero(1, 1), 0.0}, 5e-4);
  const auto e = eigenvalues(d.A);
  for (std::complex<double> want : {std::complex<double>(1, 0), {0.9996, 0.0020824}, {0.9996, -0.0020824},
                                    {0.77757, 0.54359}, {0.77757, -0.54359}, {0.99966, 0.0056896},
                                    {0.99966, -0.0056896}}) {
    expect_contains(e, want, 1e-4);
  }
}

}  // namespace
}  // namespace hilnet::design
