// Linear-quadratic regulators and steady-state Kalman filters, as free
// functions returning result structs (Drake's style). Not real-time safe.
#pragma once

#include "controller_client/riccati.h"

#include <Eigen/Dense>

#include <complex>
#include <vector>

namespace hilnet::design {

struct LqrResult {
  Eigen::MatrixXd K;  // u = -K x
  Eigen::MatrixXd S;  // Riccati solution
  std::vector<std::complex<double>> poles;  // eig(A - B K)
  double relative_residual = 0;
};

// Continuous: minimise integral of x'Qx + u'Ru + 2x'Nu.
LqrResult lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
              const Eigen::MatrixXd& N = Eigen::MatrixXd());
// Discrete: minimise sum of x'Qx + u'Ru + 2x'Nu.
LqrResult dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
               const Eigen::MatrixXd& N = Eigen::MatrixXd());

// Integrators on the outputs C x appended as new states:
// continuous [[A, 0], [C, 0]], [B; 0]; discrete [[A, 0], [C, I]], [B; 0]
// (x_I[k+1] = x_I[k] + C x[k]).
struct Augmented {
  Eigen::MatrixXd A, B;
};
Augmented augment_integrators(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                              bool discrete);

// Steady-state discrete Kalman filter for x[k+1] = A x + G w, y = C x + v,
// E[ww'] = Qn, E[vv'] = Rn (MATLAB's dlqe): M is the current-estimator gain
// (x^[k|k] = x^[k|k-1] + M (y - C x^[k|k-1])), L = A M the predictor gain,
// P the a-priori and Z the a-posteriori error covariance.
struct KalmanResult {
  Eigen::MatrixXd M, L, P, Z;
  std::vector<std::complex<double>> poles;  // eig(A - L C)
};
KalmanResult dlqe(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& C,
                  const Eigen::MatrixXd& Qn, const Eigen::MatrixXd& Rn);

// Steady-state continuous Kalman filter for x' = A x + G w, y = C x + v
// (MATLAB's kalman/lqe): x^' = A x^ + B u + L (y - C x^), L = P C' Rn^-1.
struct ContinuousKalmanResult {
  Eigen::MatrixXd L, P;
  std::vector<std::complex<double>> poles;  // eig(A - L C)
};
ContinuousKalmanResult kalman(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& C,
                              const Eigen::MatrixXd& Qn, const Eigen::MatrixXd& Rn);

std::vector<std::complex<double>> eigenvalues(const Eigen::MatrixXd& A);

// A diagonal weight or covariance matrix from a configuration's list; throws
// std::invalid_argument "NAME: expected N entries, got M" for a wrong length.
Eigen::MatrixXd diagonal_weights(const std::vector<double>& d, std::size_t n, const char* name);

}  // namespace hilnet::design
