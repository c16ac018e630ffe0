// Sliding control of the magnetic bearing, Salvatore (1998) ch. 5: a
// boundary-layer sliding controller on the feedback-linearised plant, in the
// three variants of the thesis:
//   kMass                  mass uncertainty, C known: (5.27)-(5.52)
//   kMassActuatorInside    mass and actuator uncertainty, estimates inside the
//                          linearising transformation: (5.53)-(5.59)
//   kMassActuatorOutside   estimates outside it: (5.60)-(5.65)
// s = d(x~)/dt + lambda x~ with x~ = x - x_d; velocity by backward difference
// (5.45) or the two-sample mean (5.47); the boundary layer follows the
// balance conditions, discretised as (5.48)-(5.52) (and the same way for
// (5.64)-(5.65)).
#pragma once

#include "common/reference.h"

namespace hilnet {

struct SlidingParams {
  enum class Variant { kMass, kMassActuatorInside, kMassActuatorOutside } variant = Variant::kMass;
  enum class Velocity { kBackwardDifference, kTwoSampleMean } velocity = Velocity::kTwoSampleMean;
  double lambda_rad_s = 750.0;
  double eta_m_per_s2 = 10.0;                      // eta, the power of attraction
  double mass_min_kg = 1.035, mass_max_kg = 1.265;  // (5.31)
  double actuator_constant_n_m2_per_a2 = 2.69e-6;   // kMass: the C used, sqrt(C1 C2)
  double actuator_constant_min = 2.43e-6, actuator_constant_max = 2.97e-6;  // §5.5
  double disturbance_estimate_n = 0.0;             // d^
  double disturbance_bound_n = 0.2;                // D: |d - d^| <= D
  double permeability_offset_m = 20e-6;
  double nominal_gap_m = 260e-6;
  double sample_period_s = 2e-4;
  bool allow_lambda_above_sampling_bound = false;  // lambda <= f_s / 5 otherwise (§5.3)
};

struct SlidingOutput {
  double i1_a, i2_a;
  double s, phi, k_bar, u;  // for the record (thesis Figs. 5-6 to 5-11)
};

class SlidingController {
 public:
  // Not real-time safe: throws std::invalid_argument naming a bad parameter.
  explicit SlidingController(const SlidingParams& p);

  // Real-time safe.
  void reset(double x_m, const ReferenceState& r) noexcept;
  SlidingOutput step(double x_m, const ReferenceState& r) noexcept;
  // Real-time safe: new parameters (lambda, eta, ...) take over the position
  // history and boundary layer of the previous ones.
  void continue_from(const SlidingController& previous) noexcept;


 private:
  double gain_k(double accel_d, double xt_dot) const noexcept;  // k(x); k(x_d) with xt_dot = 0
  void boundary_layer(double k_d, double& phi, double& phi_dot) const noexcept;

  SlidingParams p_;
  double m_hat_, c_hat_, beta_, b_hat_inv_, big_m_;
  double x1_ = 0, x2_ = 0;  // previous positions
  double phi_ = 0;
  int history_ = 0;
};

}  // namespace hilnet
