#include "common/reference.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hilnet {

namespace {

// Thesis §7.5: y = k tau^3 up to half the rise time, mirrored after it, so the
// acceleration is +-6 k t_s / 2 with one jump at half the rise time.
ReferenceState cubic_steps_at(const ReferenceSettings& r, double t) noexcept {
  ReferenceState x{r.offset_m, 0.0, 0.0};
  if (t < r.start_s || r.steps <= 0) return x;
  const double since = t - r.start_s;
  const int i = std::min(static_cast<int>(since / r.step_interval_s), r.steps - 1);
  const double tau = since - i * r.step_interval_s;
  const double from = r.offset_m + (i % 2 == 0 ? 0.0 : r.step_m);
  const double dir = i % 2 == 0 ? 1.0 : -1.0;
  const double half = 0.5 * r.rise_time_s;
  const double k = 0.5 * r.step_m / (half * half * half);
  if (tau >= r.rise_time_s) {
    x.position_m = from + dir * r.step_m;
  } else if (tau < half) {
    x = {from + dir * k * tau * tau * tau, dir * 3 * k * tau * tau, dir * 6 * k * tau};
  } else {
    const double u = r.rise_time_s - tau;
    x = {from + dir * (r.step_m - k * u * u * u), dir * 3 * k * u * u, -dir * 6 * k * u};
  }
  return x;
}

}  // namespace

double axis_reference(const ReferenceSettings& r, int axis, double t) noexcept {
  double v = 0.0, latest = -1.0;
  for (int i = 0; i < r.axis_step_count; ++i) {
    const auto& s = r.axis_steps[static_cast<std::size_t>(i)];
    if (s.axis == axis && s.at_s <= t && s.at_s >= latest) {
      v = s.value;
      latest = s.at_s;
    }
  }
  return v;
}

std::vector<TimeWindow> exposure_windows(const ReferenceSettings& r) {
  std::vector<TimeWindow> w;
  if (r.kind != ReferenceSettings::Kind::kCubicSteps) return w;
  for (int i = 0; i < r.steps; ++i) {
    const double step_s = r.start_s + i * r.step_interval_s;
    const double start = r.exposure_window == ReferenceSettings::ExposureWindow::kBeforeNextStep
                             ? step_s + r.step_interval_s - r.exposure_s
                             : step_s + r.rise_time_s + r.exposure_delay_s;
    w.push_back({start, start + r.exposure_s});
  }
  return w;
}

double reference_at(const ReferenceSettings& r, double t) noexcept {
  switch (r.kind) {
    case ReferenceSettings::Kind::kCubicSteps:
      return cubic_steps_at(r, t).position_m;
    case ReferenceSettings::Kind::kAxisSteps:
      return axis_reference(r, 0, t);
    case ReferenceSettings::Kind::kStep:
      return t < r.step_time_s ? r.initial_m : r.final_m;
    case ReferenceSettings::Kind::kSine:
      if (t < r.start_s) return r.offset_m;
      return r.offset_m + r.amplitude_m * std::sin(2.0 * std::numbers::pi * r.frequency_hz * (t - r.start_s));
  }
  return 0.0;
}

ReferenceState reference_state_at(const ReferenceSettings& r, double t) noexcept {
  if (r.kind == ReferenceSettings::Kind::kCubicSteps) return cubic_steps_at(r, t);
  ReferenceState x{reference_at(r, t), 0.0, 0.0};
  if (r.kind == ReferenceSettings::Kind::kSine && t >= r.start_s) {
    const double w = 2.0 * std::numbers::pi * r.frequency_hz, ph = w * (t - r.start_s);
    x.velocity_m_per_s = r.amplitude_m * w * std::cos(ph);
    x.acceleration_m_per_s2 = -r.amplitude_m * w * w * std::sin(ph);
  }
  return x;
}

}  // namespace hilnet
