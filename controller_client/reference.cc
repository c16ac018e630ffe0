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

}  // namespace hilnet
