// Reference generators. Real-time safe after construction.
#pragma once

#include <array>
#include <vector>

namespace hilnet {

struct ReferenceSettings {
  enum class Kind { kStep, kSine, kCubicSteps, kAxisSteps } kind = Kind::kStep;
  double initial_m = 0.0;     // step: value before step_time_s
  double final_m = 25e-6;     // step: value after
  double step_time_s = 0.5;
  double offset_m = 0.0;      // sine
  double amplitude_m = 50e-6;
  double frequency_hz = 40.0;
  double start_s = 0.0;       // sine, cubic_steps: the motion starts here (offset before)
  // cubic_steps (thesis §7.5): from offset_m, steps of step_m then -step_m
  // alternately, each a cubic reaching the set point after rise_time_s, one
  // every step_interval_s; after each rise, an exposure window of exposure_s:
  //   after_rise        starts exposure_delay_s (the settling allowance) after the rise;
  //   before_next_step  ends when the next step starts (all the rest is settling).
  double step_m = 0.02;
  double rise_time_s = 0.5;
  double step_interval_s = 1.0;
  int steps = 4;
  double exposure_s = 0.5;
  enum class ExposureWindow { kAfterRise, kBeforeNextStep } exposure_window = ExposureWindow::kAfterRise;
  double exposure_delay_s = 0.0;
  // axis_steps (the maglev stage): from at_s on, axis `axis` (0..5: x, y, phi,
  // z, theta, psi) holds `value` (m or rad); before its first step, 0.
  struct AxisStep {
    int axis;
    double at_s, value;
  };
  std::array<AxisStep, 16> axis_steps{};
  int axis_step_count = 0;
};

// The set point of one axis of an axis_steps reference.
double axis_reference(const ReferenceSettings& r, int axis, double t_s) noexcept;

double reference_at(const ReferenceSettings& r, double t_s) noexcept;

// Value and its first two time derivatives (zero for a step: its derivatives
// are impulses, which is why the thesis drives sliding control with a sine).
struct ReferenceState {
  double position_m, velocity_m_per_s, acceleration_m_per_s2;
};
ReferenceState reference_state_at(const ReferenceSettings& r, double t_s) noexcept;

// The exposure windows [start, end) of a cubic_steps reference, one after each rise.
struct TimeWindow {
  double start_s, end_s;
};
std::vector<TimeWindow> exposure_windows(const ReferenceSettings& r);

}  // namespace hilnet
