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

// SISO state space to transfer function (Faddeev-LeVerrier); leading numerator
// zeros are trimmed.
TransferFunction ss2tf(const StateSpace& sys);
// SISO transfer function to controllable canonical state space (proper only).
StateSpace tf2ss(const TransferFunction& tf);

// Roots of a polynomial (companion-matrix eigenvalues).
std::vector<std::complex<double>> roots(const std::vector<double>& poly);

}  // namespace hilnet::design
