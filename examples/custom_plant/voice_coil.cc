// A plant of one's own, built outside hilnet as a plugin: a voice-coil
// actuator on a flexure guide, the positioning axis of many a precision
// stage. The mass rides on a flexure (a spring with a little damping) between
// two hard stops; a current amplifier of finite bandwidth drives the coil
// from a 16-bit D/A; a linear encoder reads the position in whole counts.
//
//   m x'' = -k x - c x' + Kf i,      L/R amplifier: i' = (i_cmd - i) w_amp
//
// All in SI units. hilnet integrates the derivatives (RK4, `substeps` steps
// per sample), samples the sensor chain and holds the actuator chain.
#include <hilnet/plant_server/user_plant.h>

#include <algorithm>
#include <cmath>

namespace {

using hilnet::ChannelValues;
using hilnet::StateVector;

class VoiceCoilStage final : public hilnet::PlantModel {
 public:
  enum State : std::size_t { kPosition, kVelocity, kCurrent, kStates };

  // The scenario's plant: {params: {...}}: each with a default, checked
  // against a range, unknown keys refused, all with one-line errors naming
  // the scenario and the key.
  explicit VoiceCoilStage(hilnet::ConfigNode p)
      : mass_kg_(p.number("mass_kg", 0.25, 1e-3, 100)),
        stiffness_n_per_m_(p.number("flexure_stiffness_n_per_m", 400.0, 0, 1e7)),
        damping_n_s_per_m_(p.number("flexure_damping_n_s_per_m", 0.5, 0, 1e4)),
        force_constant_n_per_a_(p.number("force_constant_n_per_a", 8.0, 1e-3, 1e3)),
        amplifier_bandwidth_hz_(p.number("amplifier_bandwidth_hz", 2000.0, 1, 1e6)),
        current_limit_a_(p.number("current_limit_a", 2.0, 1e-3, 100)),
        encoder_resolution_m_(p.number("encoder_resolution_m", 0.1e-6, 1e-12, 1e-3)),
        travel_m_(p.number("travel_m", 2e-3, 1e-6, 1)),
        substeps_(static_cast<int>(p.integer("substeps", 10, 1, 1000))) {
    p.finish();
    // 16 bits over +-current_limit_a.
    dac_a_per_count_ = 2.0 * current_limit_a_ / 65536.0;
  }

  std::string kind() const override { return "voice_coil"; }
  std::string constraint_message() const override { return "the carriage hit a hard stop"; }
  std::vector<std::string> state_names() const override { return {"position_m", "velocity_m_per_s", "coil_current_a"}; }
  std::vector<std::string> truth_names() const override { return {"true_position_m"}; }
  std::size_t state_size() const override { return kStates; }
  std::size_t command_size() const override { return 1; }
  std::size_t measurement_size() const override { return 1; }
  int substeps() const noexcept override { return substeps_; }

  hilnet::PlantDescriptor descriptor(const std::string& instance, double sample_rate_hz) const override {
    hilnet::PlantDescriptor d;
    d.plant = kind();
    d.instance = instance;
    d.sample_rate_hz = sample_rate_hz;
    // name, unit, SI per count, volts per count, offset, min, max, operating value
    d.measurements.push_back({"position", "m", encoder_resolution_m_, 1.0, 0.0, -travel_m_, travel_m_, 0.0});
    d.commands.push_back({"coil_current", "A", dac_a_per_count_, 1.0, 0.0, -current_limit_a_, current_limit_a_, 0.0});
    return d;
  }

  void initial_state(StateVector& x) const noexcept override { x.fill(0.0); }

  void derivatives(double, const StateVector& x, const ChannelValues& held, StateVector& xdot) const noexcept override {
    const double force_n = -stiffness_n_per_m_ * x[kPosition] - damping_n_s_per_m_ * x[kVelocity] +
                           force_constant_n_per_a_ * x[kCurrent];
    xdot[kPosition] = x[kVelocity];
    xdot[kVelocity] = force_n / mass_kg_;
    xdot[kCurrent] = (held[0] - x[kCurrent]) * 2.0 * M_PI * amplifier_bandwidth_hz_;
  }

  // The hard stops: the carriage stays at the stop and loses its speed.
  bool constrain(StateVector& x) const noexcept override {
    if (std::fabs(x[kPosition]) < travel_m_) return false;
    x[kPosition] = std::clamp(x[kPosition], -travel_m_, travel_m_);
    x[kVelocity] = 0.0;
    return true;
  }

  // The encoder counts whole lines.
  void sense(double, const StateVector& x, std::array<int32_t, hilnet::kMaxChannels>& counts) const noexcept override {
    counts[0] = static_cast<int32_t>(std::floor(x[kPosition] / encoder_resolution_m_));
  }

  // The D/A: clamp to the amplifier's range, then whole counts.
  hilnet::ActuationResult actuate(const ChannelValues& command, ChannelValues& held,
                                  ChannelValues& applied) const noexcept override {
    const double wanted_a = std::isfinite(command[0]) ? command[0] : 0.0;
    const double clamped_a = std::clamp(wanted_a, -current_limit_a_, current_limit_a_ - dac_a_per_count_);
    held[0] = std::round(clamped_a / dac_a_per_count_) * dac_a_per_count_;
    applied[0] = held[0];
    return {clamped_a != wanted_a};
  }

  void safe_actuation(ChannelValues& held, ChannelValues& applied) const noexcept override { held[0] = applied[0] = 0.0; }
  void truth(double, const StateVector& x, double* out) const noexcept override { out[0] = x[kPosition]; }
  void hold_exact(const ChannelValues& command, ChannelValues& held) const noexcept override { held[0] = command[0]; }
  void sensed_si(const StateVector& x, double* y) const noexcept override { y[0] = x[kPosition]; }

 private:
  double mass_kg_, stiffness_n_per_m_, damping_n_s_per_m_, force_constant_n_per_a_;
  double amplifier_bandwidth_hz_, current_limit_a_, encoder_resolution_m_, travel_m_;
  int substeps_;
  double dac_a_per_count_ = 0.0;
};

}  // namespace

HILNET_PLANT_PLUGIN(VoiceCoilStage)
