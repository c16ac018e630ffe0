// Riccati solvers and LQR against known solutions, including the maglev
// stage's horizontal design whose weights span ten decades (SPEC.md §3).
#include "controller_client/c2d.h"
#include "controller_client/lqr.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hilnet::design {
namespace {

using Eigen::MatrixXd;

TEST(Riccati, ScalarClosedForm) {
  // x' = a x + b u, J = q x^2 + r u^2: X = r (a + sqrt(a^2 + b^2 q / r)) / b^2.
  const double a = 2, b = 3, q = 5, r = 7;
  const auto s = care(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b), MatrixXd::Constant(1, 1, q),
                      MatrixXd::Constant(1, 1, r));
  EXPECT_NEAR(s.X(0, 0), r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b), 1e-12);
}

TEST(Riccati, DoubleIntegratorClosedForm) {
  // A = [0 1; 0 0], B = [0; 1], Q = I, R = 1: K = [1, sqrt(3)].
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const auto r = lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  EXPECT_NEAR(r.K(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(r.K(0, 1), std::sqrt(3.0), 1e-12);
}

TEST(Riccati, CrossTermEqualsShiftedProblem) {
  // With N, the optimum equals the N-free problem for A - B R^-1 N', Q - N R^-1 N'.
  MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1), N(2, 1);
  A << 0.9, 0.2, -0.1, 1.05;
  B << 0.1, 0.5;
  Q << 2, 0.3, 0.3, 1;
  R << 0.5;
  N << 0.1, -0.2;
  const auto with = dlqr(A, B, Q, R, N);
  const auto shifted = dare(A - B * R.inverse() * N.transpose(), B, Q - N * R.inverse() * N.transpose(), R);
  EXPECT_LT((with.S - shifted.X).norm(), 1e-10 * with.S.norm());
  for (auto p : with.poles) EXPECT_LT(std::abs(p), 1.0);
}

TEST(Riccati, DiscreteMatchesTheLimitOfTheRecursion) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1.0, 0.01, 0.3, 1.0;  // unstable
  B << 0.0, 0.01;
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  MatrixXd X = Q;
  for (int i = 0; i < 200000; ++i) {
    const MatrixXd S = A.transpose() * X * B;
    X = A.transpose() * X * A - S * (R + B.transpose() * X * B).inverse() * S.transpose() + Q;
  }
  const auto s = dare(A, B, Q, R);
  EXPECT_LT((s.X - X).norm(), 1e-8 * X.norm());
}

TEST(Riccati, ClearErrors) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, 2;
  B << 1, 0;  // the mode at 2 is not controllable
  EXPECT_THROW(care(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)), std::invalid_argument);
  try {
    care(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not stabilisable"), std::string::npos) << e.what();
  }
  B << 1, 1;
  try {
    care(A, B, MatrixXd::Identity(2, 2), MatrixXd::Constant(1, 1, -1.0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("R is not positive definite"), std::string::npos) << e.what();
  }
  EXPECT_THROW(care(A, B, MatrixXd::Identity(3, 3), MatrixXd::Identity(1, 1)), std::invalid_argument);
}

TEST(Lqr, MaglevHorizontalDesignWithTenDecadesOfWeights) {
  // SPEC.md §3: pure-mass horizontal mode, integrators on x, y, phi.
  const double kf = 20.15, m = 5.91, izz = 0.054, l1y = 49.745e-3, l2y = 52.719e-3;
  MatrixXd A = MatrixXd::Zero(6, 6), B = MatrixXd::Zero(6, 3), C = MatrixXd::Zero(3, 6);
  A.topRightCorner(3, 3).setIdentity();
  B(3, 2) = kf / m;
  B(4, 0) = kf / m;
  B(4, 1) = kf / m;
  B(5, 0) = -kf * l1y / izz;
  B(5, 1) = kf * l2y / izz;
  C.leftCols(3).setIdentity();
  const Augmented aug = augment_integrators(A, B, C, false);
  Eigen::VectorXd q(9);
  q << 1e4, 1e4, 1e5, 1, 1, 1, 1e8, 1e8, 1e10;
  const auto r = lqr(aug.A, aug.B, q.asDiagonal(), MatrixXd::Identity(3, 3));
  EXPECT_LT(r.relative_residual, 1e-12);
  const std::vector<std::complex<double>> paper{{-135.60, 0}, {-74.556, 119.95}, {-74.556, -119.95},
                                                          {-35.685, 0}, {-31.912, 0}, {-19.047, 31.430},
                                                          {-19.047, -31.430}, {-16.808, 28.034}, {-16.808, -28.034}};
  ASSERT_EQ(r.poles.size(), paper.size());
  for (const auto& p : paper) {  // every printed pole has a computed one within 0.01 % of its size
    double nearest = INFINITY;
    for (const auto& g : r.poles) nearest = std::min(nearest, std::abs(g - p));
    EXPECT_LT(nearest, 1e-4 * std::abs(p)) << p;
  }
  // The paper's gain (23), read with its lost decimal points (SPEC.md §3), is in
  // K to four significant digits (the printed values' own precision).
  for (double printed : {408.9, -1021.3, 7269.6, 628.0, 19.22}) {
    bool found = false;
    for (Eigen::Index i = 0; i < r.K.size(); ++i) found = found || std::abs(r.K(i) - printed) <= 0.5e-3 * std::abs(printed);
    EXPECT_TRUE(found) << printed << " not in K =\n" << r.K;
  }
}

TEST(Lqr, DiscreteConvergesToContinuousAsTsGoesToZero) {
  // dlqr of the ZOH model with Q T, R T tends to lqr's gain as T -> 0.
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 17080.745, 0;  // the bearing's linearised plant (3.3)
  B << 0, 23.913;
  const MatrixXd Q = Eigen::Vector2d(1e6, 1.0).asDiagonal(), R = MatrixXd::Identity(1, 1);
  const auto c = lqr(A, B, Q, R);
  double previous = INFINITY;
  for (double T : {1e-3, 1e-4, 1e-5, 1e-6}) {
    const StateSpace d = c2d_zoh({A, B, MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 1), 0.0}, T);
    const auto k = dlqr(d.A, d.B, Q * T, R * T);
    const double err = (k.K - c.K).norm() / c.K.norm();
    EXPECT_LT(err, previous) << T;
    previous = err;
  }
  EXPECT_LT(previous, 1e-3);  // first order in T
}

TEST(Kalman, ContinuousScalarClosedForm) {
  // x' = a x + w, y = x + v: P = r (a + sqrt(a^2 + q / r)), L = P / r.
  const double a = -1.0, q = 4.0, rv = 0.25;
  const auto k = kalman(MatrixXd::Constant(1, 1, a), MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1),
                        MatrixXd::Constant(1, 1, q), MatrixXd::Constant(1, 1, rv));
  const double P = rv * (a + std::sqrt(a * a + q / rv));
  EXPECT_NEAR(k.P(0, 0), P, 1e-12);
  EXPECT_NEAR(k.L(0, 0), P / rv, 1e-12);
  EXPECT_LT(k.poles[0].real(), 0.0);
}

TEST(Riccati, ResidualsAtRoundingLevel) {
  MatrixXd A(3, 3), B(3, 1);
  A << 0, 1, 0, 0, 0, 1, 1, -2, 3;
  B << 0, 0, 1;
  Eigen::Vector3d q(1e-2, 1e3, 1e8);  // eleven decades
  const auto c = care(A, B, q.asDiagonal(), MatrixXd::Identity(1, 1));
  EXPECT_LT(c.relative_residual, 1e-9);
  const StateSpace d = c2d_zoh({A, B, MatrixXd::Identity(3, 3), MatrixXd::Zero(3, 1), 0.0}, 1e-3);
  const auto dd = dare(d.A, d.B, q.asDiagonal(), MatrixXd::Identity(1, 1));
  EXPECT_LT(dd.relative_residual, 1e-9);
}

TEST(Kalman, ScalarClosedForm) {
  // x[k+1] = x + w, y = x + v: P = (q + sqrt(q^2 + 4 q r)) / 2, M = P / (P + r).
  const double q = 0.5, rv = 2.0;
  const auto k = dlqe(MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1),
                      MatrixXd::Constant(1, 1, q), MatrixXd::Constant(1, 1, rv));
  const double P = (q + std::sqrt(q * q + 4 * q * rv)) / 2;
  EXPECT_NEAR(k.P(0, 0), P, 1e-12);
  EXPECT_NEAR(k.M(0, 0), P / (P + rv), 1e-12);
  EXPECT_NEAR(k.Z(0, 0), P * rv / (P + rv), 1e-12);
}

}  // namespace
}  // namespace hilnet::design
