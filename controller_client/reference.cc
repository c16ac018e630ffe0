#include "controller_client/reference.h"

#include <cmath>
#include <numbers>

namespace hilnet {

double reference_at(const ReferenceSettings& r, double t) noexcept {
  switch (r.kind) {
    case ReferenceSettings::Kind::kStep:
      return t < r.step_time_s ? r.initial_m : r.final_m;
    case ReferenceSettings::Kind::kSine:
      if (t < r.start_s) return r.offset_m;
      return r.offset_m + r.amplitude_m * std::sin(2.0 * std::numbers::pi * r.frequency_hz * (t - r.start_s));
  }
  return 0.0;
}

ReferenceState reference_state_at(const ReferenceSettings& r, double t) noexcept {
  ReferenceState x{reference_at(r, t), 0.0, 0.0};
  if (r.kind == ReferenceSettings::Kind::kSine && t >= r.start_s) {
    const double w = 2.0 * std::numbers::pi * r.frequency_hz, ph = w * (t - r.start_s);
    x.velocity_m_per_s = r.amplitude_m * w * std::cos(ph);
    x.acceleration_m_per_s2 = -r.amplitude_m * w * w * std::sin(ph);
  }
  return x;
}

}  // namespace hilnet
