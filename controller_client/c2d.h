// Continuous-to-discrete conversion and transfer functions (the part of the
// design library the foundation needs). Not real-time safe.
#pragma once

#include <Eigen/Dense>

#include <complex>
#include <vector>

namespace hilnet::design {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  double Ts = 0.0;  // 0: continuous
};

// Polynomials in descending powers: {1, a1, a0} is s^2 + a1 s + a0.
struct TransferFunction {
  std::vector<double> num;
  std::vector<double> den;
  double Ts = 0.0;
};

// Zero-order-hold equivalent: exact discretisation with piecewise-constant input.
StateSpace c2d_zoh(const StateSpace& sys, double Ts);

// Frequency response at w rad/s of the zero-order-hold discretisation of a
// SISO sys whose input is delayed by tau_s >= 0 (any fraction of a sample):
// with tau = m Ts + f, x[k+1] = Ad x[k] + G1 u[k-m-1] + G0 u[k-m], the
// modified z-transform. A DAC update that lands f after the sample.
std::complex<double> zoh_delayed_response(const StateSpace& sys, double Ts, double tau_s, double w_rad_s);

// Bilinear (Tustin) transform s = a (z - 1)/(z + 1) with a = 2/Ts, or with
// prewarping a = w0 / tan(w0 Ts / 2) so the response matches exactly at w0.
StateSpace c2d_tustin(const StateSpace& sys, double Ts, double prewarp_rad_s = 0.0);

// Pole-zero matching (Franklin, Powell & Workman): poles and finite zeros map
// by z = e^(s Ts), zeros at infinity to z = -1, and the gain is matched at DC
// (or, with an integrator, at a frequency far below Nyquist).
TransferFunction c2d_matched(const TransferFunction& tf, double Ts);

// The polynomial with the given roots (complex pairs give real coefficients).
std::vector<double> poly(const std::vector<std::complex<double>>& roots);
// Evaluates num/den at a complex point.
std::complex<double> evaluate(const TransferFunction& tf, std::complex<double> x);

// SISO state space to transfer function (Faddeev-LeVerrier); leading numerator
// zeros are trimmed.
TransferFunction ss2tf(const StateSpace& sys);
// SISO transfer function to controllable canonical state space (proper only).
StateSpace tf2ss(const TransferFunction& tf);

// Roots of a polynomial (companion-matrix eigenvalues).
std::vector<std::complex<double>> roots(const std::vector<double>& poly);

}  // namespace hilnet::design
