// Reference generators. Real-time safe after construction.
#pragma once

namespace hilnet {

struct ReferenceSettings {
  enum class Kind { kStep, kSine } kind = Kind::kStep;
  double initial_m = 0.0;     // step: value before step_time_s
  double final_m = 25e-6;     // step: value after
  double step_time_s = 0.5;
  double offset_m = 0.0;      // sine
  double amplitude_m = 50e-6;
  double frequency_hz = 40.0;
  double start_s = 0.0;       // sine starts here (offset before)
};

double reference_at(const ReferenceSettings& r, double t_s) noexcept;

// Value and its first two time derivatives (zero for a step: its derivatives
// are impulses, which is why the thesis drives sliding control with a sine).
struct ReferenceState {
  double position_m, velocity_m_per_s, acceleration_m_per_s2;
};
ReferenceState reference_state_at(const ReferenceSettings& r, double t_s) noexcept;

}  // namespace hilnet
