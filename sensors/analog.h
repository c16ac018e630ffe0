// Continuous analogue elements whose state lives in the plant's state vector.
// All methods are real-time safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hilnet::sensors {

// First-order low-pass with DC gain: y' = w (gain * u - y). The thesis's passive
// RC divide-by-two anti-alias filter (gain 1/2, 670 Hz) is one of these.
struct FirstOrderLag {
  double gain = 1.0;
  double bandwidth_hz = 0.0;  // 0 means no dynamics: y = gain * u at once

  bool has_dynamics() const noexcept { return bandwidth_hz > 0.0; }
  double pole_rad_s() const noexcept { return 2.0 * std::numbers::pi * bandwidth_hz; }
  double derivative(double y, double u) const noexcept { return pole_rad_s() * (gain * u - y); }
};

// Transconductance amplifier driving a coil: current follows gain * volts through
// a first-order lag of the given bandwidth, limited to +-limit_a.
struct CurrentAmplifier {
  double gain_a_per_v = 0.127;
  double limit_a = 1.27;
  double bandwidth_hz = 12000.0;

  double target_a(double volts) const noexcept {
    return std::clamp(gain_a_per_v * volts, -limit_a, limit_a);
  }
  double derivative(double current_a, double volts) const noexcept {
    return 2.0 * std::numbers::pi * bandwidth_hz * (target_a(volts) - current_a);
  }
};

}  // namespace hilnet::sensors
