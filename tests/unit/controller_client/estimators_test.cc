// Current estimator (thesis 8.15-8.17) and reduced-order observer (paper 25-29).
#include "controller_client/c2d.h"
#include "controller_client/estimators.h"
#include "controller_client/lqr.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hilnet::design {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The bearing's linearised plant at 5 kHz: position measured, velocity not.
StateSpace bearing_zoh() {
  MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, 17080.745, 0;
  B << 0, 23.913;
  C << 1, 0;
  return c2d_zoh({A, B, C, MatrixXd::Zero(1, 1), 0.0}, 2e-4);
}

TEST(CurrentEstimator, ErrorDecaysWithTheKalmanPoles) {
  const StateSpace d = bearing_zoh();
  MatrixXd G(2, 1);
  G << 0, 1;  // process noise enters as a velocity disturbance
  const KalmanResult k = dlqe(d.A, G, d.C, MatrixXd::Identity(1, 1) * 1e-8, MatrixXd::Identity(1, 1) * 1e-16);
  CurrentEstimator e(d.A, d.B, d.C, k.M);
  // Its error dynamics (Phi - Ke C Phi) have dlqe's poles.
  const auto p = eigenvalues(e.error_dynamics());
  for (const auto& kp : k.poles) {
    double nearest = INFINITY;
    for (const auto& q : p) nearest = std::min(nearest, std::abs(q - kp));
    EXPECT_LT(nearest, 1e-9);
  }
  // Track an open-loop run of the unstable plant from a wrong initial
  // estimate: without noise the error follows x~(k+1) = (Phi - Ke C Phi) x~(k) exactly.
  VectorXd x(2), u(1);
  x << 1e-6, 0;
  u << 1e-3;
  e.reset(VectorXd::Zero(2));
  const VectorXd e0 = x;
  MatrixXd Ae_n = MatrixXd::Identity(2, 2);
  for (int k_ = 0; k_ < 200; ++k_) {
    x = d.A * x + d.B * u;
    e.step(u, d.C * x);
    Ae_n = e.error_dynamics() * Ae_n;
  }
  const VectorXd err = x - e.estimate();
  EXPECT_LT((err - Ae_n * e0).norm(), 1e-9 * e0.norm());
  EXPECT_LT(err.norm(), 1e-3 * e0.norm());  // and it has decayed
}

TEST(ReducedOrderObserver, EstimatesTheVelocityWithoutDifferentiating) {
  const StateSpace d = bearing_zoh();
  // Observer pole for the velocity at z = 0.5: F = A22 - L A12 = 0.5.
  MatrixXd L(1, 1);
  L << (d.A(1, 1) - 0.5) / d.A(0, 1);
  const ReducedOrderObserver o = reduced_order_observer(d.A, d.B, 1, L);
  EXPECT_NEAR(o.F(0, 0), 0.5, 1e-12);
  VectorXd x(2), u(1);
  x << 2e-6, 1e-4;
  u << 2e-3;
  double b = 0.0;  // so the initial velocity estimate is L x1, wrong
  for (int k = 0; k < 60; ++k) {
    const double x1 = x(0);
    b = o.F(0, 0) * b + o.G(0, 0) * x1 + o.H(0, 0) * u(0);
    x = d.A * x + d.B * u;
  }
  const double v_hat = b + L(0, 0) * x(0);
  EXPECT_NEAR(v_hat, x(1), 1e-9 * std::abs(x(1)) + 1e-12);
}

TEST(ReducedOrderObserver, DimensionErrorsAreNamed) {
  EXPECT_THROW(reduced_order_observer(MatrixXd::Identity(3, 3), MatrixXd::Zero(3, 1), 1, MatrixXd::Zero(1, 1)),
               std::invalid_argument);
  EXPECT_THROW(CurrentEstimator(MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace hilnet::design
