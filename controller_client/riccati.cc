#include "controller_client/riccati.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

namespace hilnet::design {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

void check_dimensions(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N) {
  const auto n = A.rows(), m = B.cols();
  auto fail = [](const std::string& what) { throw std::invalid_argument("riccati: " + what); };
  if (A.cols() != n) fail("A is " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) + ", not square");
  if (B.rows() != n) fail("B has " + std::to_string(B.rows()) + " rows, A has " + std::to_string(n));
  if (Q.rows() != n || Q.cols() != n) fail("Q must be " + std::to_string(n) + "x" + std::to_string(n));
  if (R.rows() != m || R.cols() != m) fail("R must be " + std::to_string(m) + "x" + std::to_string(m));
  if (N.size() > 0 && (N.rows() != n || N.cols() != m)) fail("N must be " + std::to_string(n) + "x" + std::to_string(m));
  if ((Q - Q.transpose()).norm() > 1e-10 * (1.0 + Q.norm())) fail("Q is not symmetric");
  if ((R - R.transpose()).norm() > 1e-10 * (1.0 + R.norm())) fail("R is not symmetric");
  Eigen::LLT<MatrixXd> llt(R);
  if (llt.info() != Eigen::Success) fail("R is not positive definite");
}

// PBH test: every eigenvalue outside the stable region must be controllable.
void check_stabilisable(const MatrixXd& A, const MatrixXd& B, bool discrete) {
  Eigen::ComplexEigenSolver<MatrixXd> es(A);
  const auto n = A.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> l = es.eigenvalues()(i);
    const bool unstable = discrete ? std::abs(l) >= 1.0 - 1e-12 : l.real() >= -1e-12;
    if (!unstable) continue;
    Eigen::MatrixXcd pbh(n, n + B.cols());
    pbh << l * Eigen::MatrixXcd::Identity(n, n) - A.cast<std::complex<double>>(), B.cast<std::complex<double>>();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(pbh);
    const double smallest = svd.singularValues()(n - 1);
    if (smallest <= 1e-10 * svd.singularValues()(0)) {
      throw std::invalid_argument("riccati: (A, B) is not stabilisable: mode " + std::to_string(l.real()) +
                                  (l.imag() >= 0 ? "+" : "") + std::to_string(l.imag()) + "j is not controllable");
    }
  }
}

// Diagonal state scaling x = D x~ that makes diag(Q) comparable (powers of 2, exact).
VectorXd balancing(const MatrixXd& Q) {
  VectorXd d = VectorXd::Ones(Q.rows());
  double ref = 0;
  int count = 0;
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    if (Q(i, i) > 0) {
      ref += std::log2(Q(i, i));
      ++count;
    }
  }
  if (count == 0) return d;
  ref /= count;
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    if (Q(i, i) > 0) d(i) = std::exp2(std::round(-(std::log2(Q(i, i)) - ref) / 2.0));
  }
  return d;
}

MatrixXd care_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& Rinv, const MatrixXd& N,
                       const MatrixXd& X) {
  const MatrixXd XBN = X * B + N;
  return A.transpose() * X + X * A - XBN * Rinv * XBN.transpose() + Q;
}

MatrixXd dare_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N,
                       const MatrixXd& X) {
  const MatrixXd S = A.transpose() * X * B + N;
  return A.transpose() * X * A - X - S * (R + B.transpose() * X * B).ldlt().solve(S.transpose()) + Q;
}

double relative(const MatrixXd& residual, const MatrixXd& Q, const MatrixXd& X) {
  return residual.norm() / (Q.norm() + X.norm() + 1e-300);
}

// Newton iterations from X while each lowers the residual; fails unless the
// final relative residual is small.
template <typename Residual, typename NewtonStep>
RiccatiSolution refine(MatrixXd X, const MatrixXd& Q, const char* name, Residual residual, NewtonStep step) {
  RiccatiSolution sol;
  double res = relative(residual(X), Q, X);
  for (int it = 0; it < 20 && res > 1e-13; ++it) {
    const MatrixXd Xn = step(X);
    const double rn = relative(residual(Xn), Q, Xn);
    if (!(rn < res)) break;
    X = Xn;
    res = rn;
    ++sol.refinement_steps;
  }
  sol.X = X;
  sol.relative_residual = res;
  if (!(res < 1e-8)) {
    throw std::invalid_argument(std::string("riccati: ") + name + " did not converge (relative residual " +
                                std::to_string(res) + ")");
  }
  return sol;
}

}  // namespace

MatrixXd lyap(const MatrixXd& F, const MatrixXd& W) {
  const auto n = F.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd K = MatrixXd::Zero(n * n, n * n);
  // vec(F'X) = (I kron F') vec X, vec(XF) = (F' kron I) vec X
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      K.block(i * n, j * n, n, n) = I(i, j) * F.transpose() + F(j, i) * I;
    }
  }
  const VectorXd x = K.partialPivLu().solve(-Eigen::Map<const VectorXd>(W.data(), n * n));
  MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

MatrixXd dlyap(const MatrixXd& F, const MatrixXd& W) {
  const auto n = F.rows();
  // vec(F'XF) = (F' kron F') vec X
  MatrixXd K = MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) K.block(i * n, j * n, n, n) = F(j, i) * F.transpose();
  }
  K -= MatrixXd::Identity(n * n, n * n);
  const VectorXd x = K.partialPivLu().solve(-Eigen::Map<const VectorXd>(W.data(), n * n));
  MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

RiccatiSolution care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N_in) {
  const MatrixXd N = N_in.size() > 0 ? N_in : MatrixXd::Zero(A.rows(), B.cols());
  check_dimensions(A, B, Q, R, N);
  check_stabilisable(A, B, false);
  const auto n = A.rows();
  const MatrixXd Rinv = R.ldlt().solve(MatrixXd::Identity(R.rows(), R.cols()));

  // Balance: x = D x~.
  const VectorXd d = balancing(Q);
  const MatrixXd Dm = d.asDiagonal(), Di = d.cwiseInverse().asDiagonal();
  const MatrixXd As = Di * A * Dm, Bs = Di * B, Qs = Dm * Q * Dm, Ns = Dm * N;

  // Stable invariant subspace of the Hamiltonian.
  const MatrixXd Ac = As - Bs * Rinv * Ns.transpose();
  const MatrixXd Qc = Qs - Ns * Rinv * Ns.transpose();
  MatrixXd H(2 * n, 2 * n);
  H << Ac, -Bs * Rinv * Bs.transpose(), -Qc, -Ac.transpose();
  Eigen::ComplexEigenSolver<MatrixXd> es(H);
  Eigen::MatrixXcd U(2 * n, n);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    if (es.eigenvalues()(i).real() < 0 && k < n) U.col(k++) = es.eigenvectors().col(i);
  }
  if (k != n) throw std::invalid_argument("riccati: no stabilising solution (Hamiltonian eigenvalues on the imaginary axis; is (Q, A) detectable?)");
  const Eigen::MatrixXcd Xc = U.bottomRows(n) * U.topRows(n).partialPivLu().inverse();
  // x = D x~ and x'Xx = x~'X~x~, so X = D^-1 X~ D^-1.
  MatrixXd X = Di * Xc.real() * Di;
  X = 0.5 * (X + X.transpose());

  // Newton-Kleinman refinement on the original, unscaled equation.
  return refine(
      X, Q, "care", [&](const MatrixXd& Xk) { return care_residual(A, B, Q, Rinv, N, Xk); },
      [&](const MatrixXd& Xk) {
        const MatrixXd K = Rinv * (B.transpose() * Xk + N.transpose());
        return lyap(A - B * K, Q + K.transpose() * R * K - N * K - K.transpose() * N.transpose());
      });
}

RiccatiSolution dare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N_in) {
  const MatrixXd N = N_in.size() > 0 ? N_in : MatrixXd::Zero(A.rows(), B.cols());
  check_dimensions(A, B, Q, R, N);
  check_stabilisable(A, B, true);
  const auto n = A.rows();
  const MatrixXd Rinv = R.ldlt().solve(MatrixXd::Identity(R.rows(), R.cols()));
  const VectorXd d = balancing(Q);
  const MatrixXd Dm = d.asDiagonal(), Di = d.cwiseInverse().asDiagonal();
  // Structure-preserving doubling on the balanced, cross-term-free problem:
  // X = A'X(I + G X)^-1 A + Q with A = A - B R^-1 N', G = B R^-1 B', Q = Q - N R^-1 N'.
  MatrixXd Ak = Di * (A - B * Rinv * N.transpose()) * Dm;
  MatrixXd Gk = Di * B * Rinv * B.transpose() * Di;
  MatrixXd Hk = Dm * (Q - N * Rinv * N.transpose()) * Dm;
  const MatrixXd I = MatrixXd::Identity(n, n);
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    const Eigen::PartialPivLU<MatrixXd> W(I + Gk * Hk);
    const MatrixXd WA = W.solve(Ak);
    const MatrixXd WG = W.solve(Gk);
    const MatrixXd Hn = Hk + Ak.transpose() * Hk * WA;
    Gk = Gk + Ak * WG * Ak.transpose();
    Ak = Ak * WA;
    const double change = (Hn - Hk).norm();
    Hk = 0.5 * (Hn + Hn.transpose());
    if (change <= 1e-14 * Hk.norm()) {
      converged = true;
      break;
    }
  }
  if (!converged || !Hk.allFinite()) throw std::invalid_argument("riccati: dare doubling did not converge (is (Q, A) detectable?)");
  MatrixXd X = Di * Hk * Di;
  X = 0.5 * (X + X.transpose());
  // Hewer refinement on the original equation.
  return refine(
      X, Q, "dare", [&](const MatrixXd& Xk) { return dare_residual(A, B, Q, R, N, Xk); },
      [&](const MatrixXd& Xk) {
        const MatrixXd K = (R + B.transpose() * Xk * B).ldlt().solve(B.transpose() * Xk * A + N.transpose());
        return dlyap(A - B * K, Q + K.transpose() * R * K - N * K - K.transpose() * N.transpose());
      });
}

}  // namespace hilnet::design
