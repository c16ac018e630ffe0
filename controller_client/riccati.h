// Algebraic Riccati equations, robust to badly scaled weights. Not real-time safe.
//
// The maglev stage's horizontal design weights span ten decades (Q from 1 to
// 1e10, SPEC.md §3) and solvers without balancing fail on it; these balance
// the state coordinates, solve, and refine with Newton's method (Kleinman for
// the continuous equation, Hewer for the discrete one) until the residual is at
// rounding level.
#pragma once

#include <Eigen/Dense>

namespace hilnet::design {

struct RiccatiSolution {
  Eigen::MatrixXd X;            // the stabilising solution, symmetric
  double relative_residual = 0;  // ||residual|| / (||Q|| + ||X||), Frobenius
  int refinement_steps = 0;
};

// A'X + XA - (XB + N) R^-1 (B'X + N') + Q = 0. N may be empty (no cross term).
// Throws std::invalid_argument: dimension mismatches, R not positive definite,
// (A, B) not stabilisable, no stabilising solution.
RiccatiSolution care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = Eigen::MatrixXd());

// X = A'XA - (A'XB + N)(R + B'XB)^-1 (B'XA + N') + Q. Same errors.
RiccatiSolution dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = Eigen::MatrixXd());

// F'X + XF + W = 0 and F'XF - X + W = 0, by Kronecker products (small systems).
Eigen::MatrixXd lyap(const Eigen::MatrixXd& F, const Eigen::MatrixXd& W);
Eigen::MatrixXd dlyap(const Eigen::MatrixXd& F, const Eigen::MatrixXd& W);

}  // namespace hilnet::design
