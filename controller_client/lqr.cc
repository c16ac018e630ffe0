#include "controller_client/lqr.h"

#include <Eigen/Eigenvalues>

#include <stdexcept>

namespace hilnet::design {

std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& A) {
  Eigen::ComplexEigenSolver<Eigen::MatrixXd> es(A);
  std::vector<std::complex<double>> v(es.eigenvalues().data(), es.eigenvalues().data() + es.eigenvalues().size());
  return v;
}

LqrResult lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
              const Eigen::MatrixXd& N) {
  const RiccatiSolution s = care(A, B, Q, R, N);
  const Eigen::MatrixXd Nn = N.size() > 0 ? N : Eigen::MatrixXd::Zero(A.rows(), B.cols());
  LqrResult r;
  r.S = s.X;
  r.K = R.ldlt().solve(B.transpose() * s.X + Nn.transpose());
  r.poles = eigenvalues(A - B * r.K);
  r.relative_residual = s.relative_residual;
  return r;
}

LqrResult dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
               const Eigen::MatrixXd& N) {
  const RiccatiSolution s = dare(A, B, Q, R, N);
  const Eigen::MatrixXd Nn = N.size() > 0 ? N : Eigen::MatrixXd::Zero(A.rows(), B.cols());
  LqrResult r;
  r.S = s.X;
  r.K = (R + B.transpose() * s.X * B).ldlt().solve(B.transpose() * s.X * A + Nn.transpose());
  r.poles = eigenvalues(A - B * r.K);
  r.relative_residual = s.relative_residual;
  return r;
}

Augmented augment_integrators(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                              bool discrete) {
  const auto n = A.rows(), m = B.cols(), p = C.rows();
  if (C.cols() != n) throw std::invalid_argument("augment_integrators: C has " + std::to_string(C.cols()) + " columns, A has " + std::to_string(n));
  Augmented a;
  a.A = Eigen::MatrixXd::Zero(n + p, n + p);
  a.A.topLeftCorner(n, n) = A;
  a.A.bottomLeftCorner(p, n) = C;
  if (discrete) a.A.bottomRightCorner(p, p).setIdentity();
  a.B = Eigen::MatrixXd::Zero(n + p, m);
  a.B.topRows(n) = B;
  return a;
}

KalmanResult dlqe(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& C,
                  const Eigen::MatrixXd& Qn, const Eigen::MatrixXd& Rn) {
  if (G.rows() != A.rows() || G.cols() != Qn.rows()) throw std::invalid_argument("dlqe: G and Qn do not fit A");
  // The filter's Riccati equation is the regulator's for (A', C').
  const RiccatiSolution s = dare(A.transpose(), C.transpose(), G * Qn * G.transpose(), Rn);
  KalmanResult k;
  k.P = s.X;
  k.M = k.P * C.transpose() * (C * k.P * C.transpose() + Rn).inverse();
  k.L = A * k.M;
  k.Z = (Eigen::MatrixXd::Identity(A.rows(), A.rows()) - k.M * C) * k.P;
  k.poles = eigenvalues(A - k.L * C);
  return k;
}

ContinuousKalmanResult kalman(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& C,
                              const Eigen::MatrixXd& Qn, const Eigen::MatrixXd& Rn) {
  if (G.rows() != A.rows() || G.cols() != Qn.rows()) throw std::invalid_argument("kalman: G and Qn do not fit A");
  const RiccatiSolution s = care(A.transpose(), C.transpose(), G * Qn * G.transpose(), Rn);
  ContinuousKalmanResult k;
  k.P = s.X;
  k.L = Rn.ldlt().solve(C * k.P).transpose();
  k.poles = eigenvalues(A - k.L * C);
  return k;
}

Eigen::MatrixXd diagonal_weights(const std::vector<double>& d, std::size_t n, const char* name) {
  if (d.size() != n) {
    throw std::invalid_argument(std::string(name) + ": expected " + std::to_string(n) + " entries, got " +
                                std::to_string(d.size()));
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) v(static_cast<Eigen::Index>(i)) = d[i];
  return v.asDiagonal();
}

}  // namespace hilnet::design
