// State estimators in the forms the source documents use. Design is not
// real-time safe; the step() of each estimator is (pre-sized, no allocation).
#pragma once

#include <Eigen/Dense>

namespace hilnet::design {

// Current estimator, thesis (8.15)-(8.17): the estimate at k uses y(k),
//   x^(k+1) = (Phi - Ke C Phi) x^(k) + (Gamma - Ke C Gamma) u(k) + Ke y(k+1).
// Ke is the current-estimator gain, e.g. dlqe's M. Error dynamics:
// x~(k+1) = (Phi - Ke C Phi) x~(k).
class CurrentEstimator {
 public:
  // Not real-time safe: throws std::invalid_argument on dimension mismatches.
  CurrentEstimator(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Gamma, const Eigen::MatrixXd& C,
                   const Eigen::MatrixXd& Ke);
  // Real-time safe: x^ = x0.
  void reset(const Eigen::VectorXd& x0) noexcept { x_ = x0; }
  // Real-time safe: folds in u(k) and the new measurement y(k+1); returns x^(k+1).
  const Eigen::VectorXd& step(const Eigen::VectorXd& u, const Eigen::VectorXd& y_next) noexcept;
  const Eigen::VectorXd& estimate() const noexcept { return x_; }
  const Eigen::MatrixXd& error_dynamics() const noexcept { return Ae_; }

 private:
  Eigen::MatrixXd Ae_, Bu_, By_;
  Eigen::VectorXd x_, next_;
};

// Reduced-order observer (Hu & Kim (25)-(27), after Franklin, Powell &
// Workman): with x = [x1; x2], x1 measured (displacements and integrator
// states) and x2 not (velocities), estimate only x2 through
//   b' = F b + G x1 + H u  (or b(k+1) = ... in discrete time),  x2^ = b + L x1,
// F = A22 - L A12, G = F L + A21 - L A11, H = B2 - L B1, which avoids
// differentiating the measurements. Error dynamics: x2~' = F x2~.
struct ReducedOrderObserver {
  Eigen::MatrixXd F, G, H, L;
};
// n1: the number of measured states, the leading ones of x. Not real-time safe.
ReducedOrderObserver reduced_order_observer(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::Index n1,
                                            const Eigen::MatrixXd& L);

}  // namespace hilnet::design
