// A PID controller for hilnet's magnetic bearing, built outside hilnet as a
// plugin (docs/extending.md). SI units: the position in metres in, the two
// coil currents in amperes out, differential around the plant's bias.
//
//   di = kp (b r - y) + ki * integral(r - y) - kd * d/dt(lowpass(y))
//   i1 = bias - di,  i2 = bias + di
//
// The derivative acts on the measurement (no kick at a reference step) and
// is filtered with time constant tau_s; the set-point weight b shapes the
// step response without changing the loop (Astrom & Hagglund's 2-DOF PID).
#include <hilnet/controller_client/user_law.h>

#include <algorithm>

namespace {

class BearingPid final : public hilnet::UserLaw {
 public:
  BearingPid(hilnet::ConfigNode params, const hilnet::UserLawContext& plant) : period_s_(1.0 / plant.sample_rate_hz) {
    if (plant.measurements.empty() || plant.measurements[0].unit != "m" || plant.commands.size() != 2) {
      throw hilnet::ConfigError(params.file() + ": bearing_pid drives a bearing (a position in m, two coil currents), not a " + plant.plant);
    }
    kp_ = params.required_number("kp_a_per_m", 0, 1e9);
    ki_ = params.required_number("ki_a_per_m_s", 0, 1e12);
    kd_ = params.required_number("kd_a_s_per_m", 0, 1e6);
    tau_s_ = params.number("tau_s", 10 * period_s_, 0, 1);
    b_ = params.number("setpoint_weight", 1.0, 0, 1);
    params.finish();  // an unknown key is refused, named
    bias_a_ = plant.commands[0].operating_value;
    limit_a_ = plant.commands[0].max_value - plant.commands[0].min_value;
  }

  void step(const hilnet::UserLawSample& s, std::span<double> commands) override {
    const double y = s.measurements[0], e = s.reference[0] - y;
    integral_a_ = std::clamp(integral_a_ + ki_ * period_s_ * e, -limit_a_, limit_a_);
    derivative_a_ = (tau_s_ * derivative_a_ + kd_ * (y - y_prev_)) / (tau_s_ + period_s_);
    y_prev_ = y;
    stepped_ = true;
    const double di = std::clamp(kp_ * (b_ * s.reference[0] - y) + integral_a_ - derivative_a_, -limit_a_, limit_a_);
    commands[0] = bias_a_ - di;
    commands[1] = bias_a_ + di;
  }

  // Taking control. A shadow has stepped on the measurements all along, so
  // its derivative is warm: keep it (from rest, it starts at zero). The
  // integral holds what the rest does not supply of what the plant applies now.
  void reset(const hilnet::UserLawSample& s) override {
    const double r = s.reference[0], y = s.measurements[0], e = r - y;
    const double applied_di = s.applied.size() == 2 ? 0.5 * (s.applied[1] - s.applied[0]) : 0.0;
    if (!stepped_) {
      y_prev_ = y;
      derivative_a_ = 0.0;
    }
    integral_a_ = std::clamp(applied_di - kp_ * (b_ * r - y) - ki_ * period_s_ * e + derivative_a_, -limit_a_, limit_a_);
  }

  // New gains (hilnet control set ... params.kp_a_per_m=...): keep the state.
  bool continue_from(const hilnet::UserLaw& running) override {
    const auto* old = dynamic_cast<const BearingPid*>(&running);
    if (old == nullptr) return false;
    integral_a_ = std::clamp(old->integral_a_, -limit_a_, limit_a_);
    derivative_a_ = old->derivative_a_;
    y_prev_ = old->y_prev_;
    stepped_ = old->stepped_;
    return true;
  }

 private:
  double period_s_, kp_ = 0, ki_ = 0, kd_ = 0, tau_s_ = 0, b_ = 1;
  double bias_a_ = 0, limit_a_ = 0;
  double integral_a_ = 0, derivative_a_ = 0, y_prev_ = 0;
  bool stepped_ = false;
};

}  // namespace

HILNET_CONTROLLER_PLUGIN(BearingPid)
