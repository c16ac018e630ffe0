#include "controller_client/estimators.h"

#include <stdexcept>
#include <string>

namespace hilnet::design {

CurrentEstimator::CurrentEstimator(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Gamma, const Eigen::MatrixXd& C,
                                   const Eigen::MatrixXd& Ke) {
  const auto n = Phi.rows();
  if (Phi.cols() != n || Gamma.rows() != n || C.cols() != n || Ke.rows() != n || Ke.cols() != C.rows()) {
    throw std::invalid_argument("current estimator: Phi " + std::to_string(n) + "x" + std::to_string(Phi.cols()) +
                                ", Gamma, C and Ke do not fit");
  }
  const Eigen::MatrixXd KC = Ke * C;
  Ae_ = Phi - KC * Phi;
  Bu_ = Gamma - KC * Gamma;
  By_ = Ke;
  x_ = Eigen::VectorXd::Zero(n);
  next_ = Eigen::VectorXd::Zero(n);
}

const Eigen::VectorXd& CurrentEstimator::step(const Eigen::VectorXd& u, const Eigen::VectorXd& y_next) noexcept {
  next_.noalias() = Ae_ * x_;
  next_.noalias() += Bu_ * u;
  next_.noalias() += By_ * y_next;
  x_.swap(next_);
  return x_;
}

ReducedOrderObserver reduced_order_observer(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::Index n1,
                                            const Eigen::MatrixXd& L) {
  const auto n = A.rows(), n2 = n - n1;
  if (A.cols() != n || B.rows() != n || n1 <= 0 || n1 >= n || L.rows() != n2 || L.cols() != n1) {
    throw std::invalid_argument("reduced-order observer: A is " + std::to_string(n) + "x" + std::to_string(A.cols()) +
                                ", " + std::to_string(n1) + " measured states; L must be " + std::to_string(n2) + "x" +
                                std::to_string(n1));
  }
  const Eigen::MatrixXd A11 = A.topLeftCorner(n1, n1), A12 = A.topRightCorner(n1, n2);
  const Eigen::MatrixXd A21 = A.bottomLeftCorner(n2, n1), A22 = A.bottomRightCorner(n2, n2);
  const Eigen::MatrixXd B1 = B.topRows(n1), B2 = B.bottomRows(n2);
  ReducedOrderObserver o;
  o.L = L;
  o.F = A22 - L * A12;
  o.G = o.F * L + A21 - L * A11;
  o.H = B2 - L * B1;
  return o;
}

}  // namespace hilnet::design
