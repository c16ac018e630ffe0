#include "controller_client/feedback_linearization.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hilnet {

FeedbackLinearization::FeedbackLinearization(const BearingModel& m) : m_(m) {
  if (!(m.mass_kg > 0) || !(m.actuator1_constant_n_m2_per_a2 > 0) || !(m.actuator2_constant_n_m2_per_a2 > 0) ||
      !(m.nominal_gap_m > 0) || m.permeability_offset_m < 0) {
    throw std::invalid_argument("feedback linearisation: mass, actuator constants and gap must be positive");
  }
}

void FeedbackLinearization::currents(double v, double x, double& i1, double& i2) const noexcept {
  // The gaps as the model sees them; never below zero (the target stops at a face).
  const double g1 = m_.permeability_offset_m + std::max(0.0, m_.nominal_gap_m + x);
  const double g2 = m_.permeability_offset_m + std::max(0.0, m_.nominal_gap_m - x);
  if (v >= 0) {
    i1 = 0.0;
    i2 = g2 * std::sqrt(m_.mass_kg * v / m_.actuator2_constant_n_m2_per_a2);
  } else {
    i1 = g1 * std::sqrt(-m_.mass_kg * v / m_.actuator1_constant_n_m2_per_a2);
    i2 = 0.0;
  }
}

double FeedbackLinearization::acceleration(double x, double i1, double i2) const noexcept {
  const double g1 = m_.permeability_offset_m + std::max(0.0, m_.nominal_gap_m + x);
  const double g2 = m_.permeability_offset_m + std::max(0.0, m_.nominal_gap_m - x);
  return (m_.actuator2_constant_n_m2_per_a2 * (i2 / g2) * (i2 / g2) -
          m_.actuator1_constant_n_m2_per_a2 * (i1 / g1) * (i1 / g1)) / m_.mass_kg;
}

}  // namespace hilnet
