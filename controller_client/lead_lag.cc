#include "controller_client/lead_lag.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hilnet {

namespace {
void check_inside_unit_circle(const char* name, double v, bool allow_one) {
  if (!std::isfinite(v) || v <= -1.0 || v > 1.0 || (!allow_one && v == 1.0)) {
    throw std::invalid_argument(std::string(name) + " must lie in (-1, 1), got " + std::to_string(v));
  }
}
}  // namespace

LeadLag::LeadLag(const LeadLagParams& p) : p_(p) {
  check_inside_unit_circle("lead_zero", p.lead_zero, false);
  check_inside_unit_circle("lead_pole", p.lead_pole, false);
  check_inside_unit_circle("lag_zero", p.lag_zero, false);
  if (!(p.output_limit > 0)) throw std::invalid_argument("output limit must be > 0");
  if (!std::isfinite(p.gain) || p.gain == 0.0) throw std::invalid_argument("gain must be finite and non-zero");
  lead_gain_ = (1.0 - p.lead_pole) / (1.0 - p.lead_zero);
  lag_gain_ = p.gain / lead_gain_;
  integral_gain_ = lag_gain_ * (1.0 - p.lag_zero);
}

void LeadLag::reset() noexcept {
  lead_out_ = lead_in_ = 0.0;
  integral_ = 0.0;
  error_prev_ = 0.0;
}

void LeadLag::initialize_bumpless(double reference, double measurement, double output) noexcept {
  // Lead at rest on the measurement (unit DC gain), error as it stands, and the
  // integral holding whatever the proportional part does not supply.
  lead_in_ = lead_out_ = measurement;
  const double e = reference - measurement;
  error_prev_ = e;
  integral_ = std::clamp(output - lag_gain_ * e - integral_gain_ * e, -p_.output_limit, p_.output_limit);
}

void LeadLag::shift_output(double delta) noexcept {
  // The output is proportional part + integral; only the integral carries
  // history the proportional part does not see again. The lead, in the
  // feedback path, depends on the measurements alone and stays as it is.
  integral_ = std::clamp(integral_ + delta, -p_.output_limit, p_.output_limit);
}

bool LeadLag::continue_from(const SisoController& previous) noexcept {
  const auto* old = dynamic_cast<const LeadLag*>(&previous);
  if (old == nullptr) return false;
  // The lead keeps its filtered measurement and the integral what it has
  // accumulated (output units): a new gain acts on the error from this sample
  // on, which is all the new gain implies; new zeros and poles act on the
  // state as it stands.
  lead_in_ = old->lead_in_;
  lead_out_ = old->lead_out_;
  integral_ = std::clamp(old->integral_, -p_.output_limit, p_.output_limit);
  error_prev_ = old->error_prev_;
  return true;
}

double LeadLag::step(double reference, double measurement) noexcept {
  // Lead, unit DC gain: y_f[k] = pole y_f[k-1] + g (y[k] - zero y[k-1]).
  const double lead = p_.lead_pole * lead_out_ + lead_gain_ * (measurement - p_.lead_zero * lead_in_);
  lead_in_ = measurement;
  lead_out_ = lead;
  const double e = reference - lead;
  // Lag K_lag (z - a)/(z - 1) = K_lag + K_lag (1 - a) / (z - 1): the integral
  // takes last sample's error, clamped to the D/A range.
  integral_ = std::clamp(integral_ + integral_gain_ * error_prev_, -p_.output_limit, p_.output_limit);
  error_prev_ = e;
  return std::clamp(lag_gain_ * e + integral_, -p_.output_limit, p_.output_limit);
}

}  // namespace hilnet
