#include "controller_client/c2d.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hilnet::design {

StateSpace c2d_zoh(const StateSpace& sys, double Ts) {
  if (!(Ts > 0)) throw std::invalid_argument("c2d_zoh: Ts must be > 0");
  const Eigen::Index n = sys.A.rows(), m = sys.B.cols();
  if (sys.A.cols() != n || sys.B.rows() != n) throw std::invalid_argument("c2d_zoh: A and B do not fit");
  // exp([[A, B], [0, 0]] Ts) = [[Ad, Bd], [0, I]]
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = sys.A * Ts;
  M.topRightCorner(n, m) = sys.B * Ts;
  const Eigen::MatrixXd E = M.exp();
  return StateSpace{E.topLeftCorner(n, n), E.topRightCorner(n, m), sys.C, sys.D, Ts};
}

std::complex<double> zoh_delayed_response(const StateSpace& sys, double Ts, double tau_s, double w_rad_s) {
  if (!(Ts > 0) || !(tau_s >= 0)) throw std::invalid_argument("zoh_delayed_response: need Ts > 0 and tau >= 0");
  const Eigen::Index n = sys.A.rows();
  const double m = std::floor(tau_s / Ts + 1e-12);
  const double f = std::max(0.0, tau_s - m * Ts);
  // The hold over [0, T - f) carries u[k-m]; over the first f of the sample, u[k-m-1].
  const StateSpace late = c2d_zoh(sys, Ts - f);
  const Eigen::MatrixXd G0 = late.B;
  Eigen::MatrixXd G1 = Eigen::MatrixXd::Zero(n, sys.B.cols());
  if (f > 0) G1 = late.A * c2d_zoh(sys, f).B;
  const Eigen::MatrixXd Ad = c2d_zoh(sys, Ts).A;
  using C = std::complex<double>;
  const C z = std::exp(C(0.0, w_rad_s * Ts));
  const Eigen::MatrixXcd zI_A = z * Eigen::MatrixXcd::Identity(n, n) - Ad.cast<C>();
  const Eigen::MatrixXcd rhs = G0.cast<C>() + G1.cast<C>() / z;
  const Eigen::MatrixXcd x = zI_A.partialPivLu().solve(rhs);
  C y = (sys.C.cast<C>() * x)(0, 0);
  // Direct feedthrough sees the value held at the sample instant.
  if (sys.D.size() > 0) y += sys.D(0, 0) * (f > 0 ? 1.0 / z : C(1.0));
  return y * std::pow(z, -m);
}

StateSpace c2d_tustin(const StateSpace& sys, double Ts, double prewarp_rad_s) {
  if (!(Ts > 0)) throw std::invalid_argument("c2d_tustin: Ts must be > 0");
  if (prewarp_rad_s < 0 || prewarp_rad_s * Ts / 2 >= M_PI / 2) {
    throw std::invalid_argument("c2d_tustin: prewarp frequency must lie in [0, Nyquist)");
  }
  const double a = prewarp_rad_s > 0 ? prewarp_rad_s / std::tan(prewarp_rad_s * Ts / 2) : 2.0 / Ts;
  const double h = 1.0 / a;
  const Eigen::Index n = sys.A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXd> M(I - h * sys.A);
  StateSpace d;
  d.Ts = Ts;
  d.A = M.solve(I + h * sys.A);
  d.B = M.solve(sys.B) * (2 * h);
  d.C = sys.C * M.inverse();
  d.D = sys.D + sys.C * M.solve(sys.B) * h;
  return d;
}

std::vector<double> poly(const std::vector<std::complex<double>>& r) {
  std::vector<std::complex<double>> c{1.0};
  for (const auto& root : r) {
    std::vector<std::complex<double>> next(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      next[i] += c[i];
      next[i + 1] -= c[i] * root;
    }
    c = next;
  }
  std::vector<double> out;
  for (const auto& v : c) out.push_back(v.real());
  return out;
}

std::complex<double> evaluate(const TransferFunction& tf, std::complex<double> x) {
  auto horner = [&](const std::vector<double>& p) {
    std::complex<double> v = 0;
    for (double c : p) v = v * x + c;
    return v;
  };
  return horner(tf.num) / horner(tf.den);
}

TransferFunction c2d_matched(const TransferFunction& tf, double Ts) {
  if (!(Ts > 0)) throw std::invalid_argument("c2d_matched: Ts must be > 0");
  const auto zeros = roots(tf.num), poles = roots(tf.den);
  if (zeros.size() > poles.size()) throw std::invalid_argument("c2d_matched: transfer function is improper");
  std::vector<std::complex<double>> dz, dp;
  for (const auto& z : zeros) dz.push_back(std::exp(z * Ts));
  for (const auto& p : poles) dp.push_back(std::exp(p * Ts));
  while (dz.size() < dp.size()) dz.push_back(-1.0);  // zeros at infinity
  TransferFunction d{poly(dz), poly(dp), Ts};
  // Match the gain at DC, or at w = 1e-3 of Nyquist when s = 0 is a pole or zero.
  bool at_origin = false;
  for (const auto& p : poles) at_origin = at_origin || std::abs(p) < 1e-12;
  for (const auto& z : zeros) at_origin = at_origin || std::abs(z) < 1e-12;
  const double w = at_origin ? 1e-3 * M_PI / Ts : 0.0;
  const std::complex<double> s(0.0, w);
  const double gain = std::abs(evaluate(tf, s)) / std::abs(evaluate(d, std::exp(s * Ts)));
  for (auto& c : d.num) c *= gain;
  // Keep the sign of the continuous gain.
  if (std::real(evaluate(tf, s) / evaluate(d, std::exp(s * Ts))) < 0) {
    for (auto& c : d.num) c = -c;
  }
  return d;
}

TransferFunction ss2tf(const StateSpace& sys) {
  const Eigen::Index n = sys.A.rows();
  if (sys.B.cols() != 1 || sys.C.rows() != 1) throw std::invalid_argument("ss2tf: system is not SISO");
  // Faddeev-LeVerrier: (sI - A)^-1 = sum_k s^(n-1-k) N_k / det(sI - A).
  std::vector<double> den(n + 1, 0.0);
  den[0] = 1.0;
  std::vector<Eigen::MatrixXd> N;
  Eigen::MatrixXd Nk = Eigen::MatrixXd::Identity(n, n);
  for (Eigen::Index k = 1; k <= n; ++k) {
    N.push_back(Nk);
    const Eigen::MatrixXd AN = sys.A * Nk;
    den[k] = -AN.trace() / static_cast<double>(k);
    Nk = AN + den[k] * Eigen::MatrixXd::Identity(n, n);
  }
  const double d = sys.D.size() > 0 ? sys.D(0, 0) : 0.0;
  std::vector<double> num(n + 1, 0.0);
  for (Eigen::Index k = 0; k < n; ++k) num[k + 1] = (sys.C * N[k] * sys.B)(0, 0);
  for (Eigen::Index k = 0; k <= n; ++k) num[k] += d * den[k];
  std::size_t first = 0;
  while (first + 1 < num.size() && std::fabs(num[first]) < 1e-14 * (1.0 + std::fabs(num.back()))) ++first;
  num.erase(num.begin(), num.begin() + static_cast<long>(first));
  return TransferFunction{num, den, sys.Ts};
}

StateSpace tf2ss(const TransferFunction& tf) {
  if (tf.den.empty() || tf.den[0] == 0.0) throw std::invalid_argument("tf2ss: leading denominator coefficient is zero");
  const std::size_t n = tf.den.size() - 1;
  if (tf.num.size() > tf.den.size()) throw std::invalid_argument("tf2ss: transfer function is improper");
  std::vector<double> den(tf.den), num(n + 1, 0.0);
  for (std::size_t i = 0; i < tf.num.size(); ++i) num[n + 1 - tf.num.size() + i] = tf.num[i];
  const double a0 = den[0];
  for (auto& v : den) v /= a0;
  for (auto& v : num) v /= a0;
  StateSpace s;
  s.Ts = tf.Ts;
  s.A = Eigen::MatrixXd::Zero(n, n);
  s.B = Eigen::MatrixXd::Zero(n, 1);
  s.C = Eigen::MatrixXd::Zero(1, n);
  s.D = Eigen::MatrixXd::Constant(1, 1, num[0]);
  for (std::size_t i = 0; i < n; ++i) s.A(0, i) = -den[i + 1];
  for (std::size_t i = 1; i < n; ++i) s.A(i, i - 1) = 1.0;
  if (n > 0) s.B(0, 0) = 1.0;
  for (std::size_t i = 0; i < n; ++i) s.C(0, i) = num[i + 1] - num[0] * den[i + 1];
  return s;
}

std::vector<std::complex<double>> roots(const std::vector<double>& poly) {
  std::size_t first = 0;
  while (first < poly.size() && poly[first] == 0.0) ++first;
  const std::size_t n = poly.size() - first - 1;
  if (first >= poly.size() || n == 0) return {};
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t i = 0; i < n; ++i) companion(0, i) = -poly[first + 1 + i] / poly[first];
  for (std::size_t i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(companion);
  std::vector<std::complex<double>> r;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) r.push_back(es.eigenvalues()(i));
  return r;
}

}  // namespace hilnet::design
