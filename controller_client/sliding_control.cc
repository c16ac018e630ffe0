#include "controller_client/sliding_control.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hilnet {

namespace {
double sat(double v) noexcept { return std::clamp(v, -1.0, 1.0); }
}  // namespace

SlidingController::SlidingController(const SlidingParams& p) : p_(p) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("sliding control: " + what);
  };
  need(p.mass_min_kg > 0 && p.mass_max_kg >= p.mass_min_kg, "need 0 < mass_min_kg <= mass_max_kg");
  need(p.actuator_constant_min > 0 && p.actuator_constant_max >= p.actuator_constant_min,
       "need 0 < actuator_constant_min <= actuator_constant_max");
  need(p.actuator_constant_n_m2_per_a2 > 0, "actuator_constant_n_m2_per_a2 must be > 0");
  need(p.lambda_rad_s > 0, "lambda_rad_s must be > 0");
  need(p.eta_m_per_s2 > 0, "eta must be > 0");
  need(p.disturbance_bound_n >= 0, "disturbance_bound_n must be >= 0");
  need(p.sample_period_s > 0, "sample period must be > 0");
  // §5.3: lambda <= nu_sampling / 5 (the thesis's 1000 rad/s at 5 kHz).
  const double bound = 1.0 / (5.0 * p.sample_period_s);
  need(p.allow_lambda_above_sampling_bound || p.lambda_rad_s <= bound,
       "lambda_rad_s " + std::to_string(p.lambda_rad_s) + " exceeds the sampling bound " + std::to_string(bound) +
           " rad/s (f_s/5); set allow_lambda_above_sampling_bound: true to use it anyway");
  m_hat_ = std::sqrt(p.mass_min_kg * p.mass_max_kg);                      // (5.32)
  c_hat_ = std::sqrt(p.actuator_constant_min * p.actuator_constant_max);
  big_m_ = std::max(p.mass_max_kg - m_hat_, m_hat_ - p.mass_min_kg);       // (5.34)
  switch (p.variant) {
    case SlidingParams::Variant::kMass:
      beta_ = std::sqrt(p.mass_max_kg / p.mass_min_kg);                    // (5.36)
      b_hat_inv_ = m_hat_ / p.actuator_constant_n_m2_per_a2;              // b^ = C / m^ (5.33)
      break;
    case SlidingParams::Variant::kMassActuatorInside:
      beta_ = std::sqrt(p.actuator_constant_max * p.mass_max_kg / (p.actuator_constant_min * p.mass_min_kg));  // (5.55)
      b_hat_inv_ = 1.0;
      break;
    case SlidingParams::Variant::kMassActuatorOutside:
      beta_ = 1.0;  // not used: (5.62)-(5.65) carry the bounds themselves
      b_hat_inv_ = 1.0;
      break;
  }
}

double SlidingController::gain_k(double a_d, double xt_dot) const noexcept {
  const double lam = p_.lambda_rad_s;
  const double D = p_.disturbance_bound_n, d_hat = p_.disturbance_estimate_n;
  switch (p_.variant) {
    case SlidingParams::Variant::kMass:  // (5.44)
      return beta_ * p_.eta_m_per_s2 + (beta_ - 1.0) * std::fabs(-a_d + lam * xt_dot) + D / m_hat_;
    case SlidingParams::Variant::kMassActuatorInside:  // (5.56)
      return (beta_ - 1.0) * std::fabs(-a_d + lam * xt_dot) + c_hat_ * D / (p_.actuator_constant_min * m_hat_) +
             (1.0 - c_hat_ / p_.actuator_constant_max) * d_hat / m_hat_ +
             p_.eta_m_per_s2 * c_hat_ * p_.mass_max_kg / (p_.actuator_constant_min * m_hat_);
    case SlidingParams::Variant::kMassActuatorOutside: {  // (5.61)
      const double cmin = p_.actuator_constant_min;
      return p_.mass_max_kg * p_.eta_m_per_s2 / cmin +
             (1.0 / cmin - 1.0 / c_hat_) * std::fabs(-m_hat_ * a_d + m_hat_ * lam * xt_dot + d_hat) +
             big_m_ / cmin * std::fabs(-a_d + lam * xt_dot) + D / cmin;
    }
  }
  return 0.0;
}

void SlidingController::boundary_layer(double k_d, double& phi, double& phi_dot) const noexcept {
  const double T = p_.sample_period_s, lam = p_.lambda_rad_s;
  double next = 0.0;
  if (p_.variant == SlidingParams::Variant::kMassActuatorOutside) {
    // (5.64) for a growing layer, (5.65) for a shrinking one, backward Euler.
    const double cmax = p_.actuator_constant_max, cmin = p_.actuator_constant_min;
    const double up = (T * cmax / p_.mass_min_kg * k_d + phi_) / (1.0 + T * cmax * m_hat_ / (c_hat_ * p_.mass_min_kg) * lam);
    next = up >= phi_ ? up
                      : (T * cmin / p_.mass_max_kg * k_d + phi_) / (1.0 + T * cmin * m_hat_ / (c_hat_ * p_.mass_max_kg) * lam);
  } else if (k_d >= lam * phi_ / beta_) {
    next = (T * beta_ * k_d + phi_) / (1.0 + lam * T);                           // (5.49)
  } else {
    next = (T * beta_ * k_d + beta_ * beta_ * phi_) / (beta_ * beta_ + lam * T);  // (5.51)
  }
  phi_dot = (next - phi_) / T;  // (5.48)
  phi = next;
}

void SlidingController::reset(double x_m, const ReferenceState& r) noexcept {
  x1_ = x2_ = x_m;
  history_ = 0;
  const double k_d = gain_k(r.acceleration_m_per_s2, 0.0);
  phi_ = p_.variant == SlidingParams::Variant::kMassActuatorOutside ? c_hat_ * k_d / (m_hat_ * p_.lambda_rad_s)
                                                                     : beta_ * k_d / p_.lambda_rad_s;  // (5.26)
}

void SlidingController::continue_from(const SlidingController& previous) noexcept {
  x1_ = previous.x1_;
  x2_ = previous.x2_;
  history_ = previous.history_;
  phi_ = previous.phi_;
}

SlidingOutput SlidingController::step(double x, const ReferenceState& r) noexcept {
  const double T = p_.sample_period_s, lam = p_.lambda_rad_s;
  // Velocity estimate from the measured positions.
  double v = 0.0;
  if (p_.velocity == SlidingParams::Velocity::kTwoSampleMean && history_ >= 2) v = (x - x2_) / (2.0 * T);  // (5.47)
  else if (history_ >= 1) v = (x - x1_) / T;                                                            // (5.45)
  x2_ = x1_;
  x1_ = x;
  history_ = std::min(history_ + 1, 2);

  const double xt = x - r.position_m, xt_dot = v - r.velocity_m_per_s;
  const double s = xt_dot + lam * xt;
  const double k = gain_k(r.acceleration_m_per_s2, xt_dot);
  const double k_d = gain_k(r.acceleration_m_per_s2, 0.0);
  double phi = 0.0, phi_dot = 0.0;
  boundary_layer(k_d, phi, phi_dot);
  phi_ = phi;
  double k_bar = 0.0, u = 0.0;
  switch (p_.variant) {
    case SlidingParams::Variant::kMass:
    case SlidingParams::Variant::kMassActuatorInside: {
      // (5.50) / (5.52)
      k_bar = k_d >= lam * phi / beta_ ? k - phi_dot / beta_ : k - beta_ * phi_dot;
      const double u_hat = r.acceleration_m_per_s2 - lam * xt_dot - p_.disturbance_estimate_n / m_hat_;  // (5.40), (5.58)
      u = b_hat_inv_ * (u_hat - k_bar * sat(s / phi));  // (5.41), (5.59)
      break;
    }
    case SlidingParams::Variant::kMassActuatorOutside: {
      k_bar = phi_dot >= 0 ? k - p_.mass_min_kg * phi_dot / p_.actuator_constant_max
                           : k - p_.mass_max_kg * phi_dot / p_.actuator_constant_min;  // (5.62)
      const double u_hat = (m_hat_ * r.acceleration_m_per_s2 - m_hat_ * lam * xt_dot - p_.disturbance_estimate_n) / c_hat_;  // (5.60)
      u = u_hat - k_bar * sat(s / phi);
      break;
    }
  }
  // Linearising transformations: (5.27)-(5.28) carry no estimates; (5.53)-(5.54) do.
  const double scale = p_.variant == SlidingParams::Variant::kMassActuatorInside ? m_hat_ / c_hat_ : 1.0;
  const double g1 = p_.permeability_offset_m + std::max(0.0, p_.nominal_gap_m + x);
  const double g2 = p_.permeability_offset_m + std::max(0.0, p_.nominal_gap_m - x);
  SlidingOutput out{0.0, 0.0, s, phi, k_bar, u};
  if (u >= 0) out.i2_a = g2 * std::sqrt(scale * u);
  else out.i1_a = g1 * std::sqrt(-scale * u);
  return out;
}

}  // namespace hilnet
