// A single-input single-output discrete controller, ros2_control style: the
// heavy work happens in construction (configure), step() is real-time safe.
#pragma once

namespace hilnet {

class SisoController {
 public:
  virtual ~SisoController() = default;
  // Real-time safe.
  virtual void reset() noexcept = 0;
  // Real-time safe: sets the internal state so the next output equals `output`
  // with the loop at rest at `measurement` (bumpless start).
  virtual void initialize_bumpless(double reference, double measurement, double output) noexcept = 0;
  // Real-time safe: the outputs it produced were replaced by others `delta`
  // away (another controller was in control); shift the state so that it
  // would have produced those, keeping what it computed from the measurements
  // (conditioning by back-calculation, for a bumpless transfer).
  virtual void shift_output(double delta) noexcept = 0;
  // Real-time safe: new parameters take over from `previous` (the same kind of
  // controller) at a sample boundary, keeping its state; false when it is of
  // another kind.
  virtual bool continue_from(const SisoController& previous) noexcept = 0;
  // Real-time safe, never allocates.
  virtual double step(double reference, double measurement) noexcept = 0;
};

}  // namespace hilnet
