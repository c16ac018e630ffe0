// What every emulated plant provides to the server loop. A model is immutable
// after construction; all mutable data (the state vector, held actuator values)
// lives in the PlantSession, as Drake keeps it in a Context.
#pragma once

#include "transport/domain_types.h"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace hilnet {

constexpr std::size_t kMaxStates = 32;
constexpr std::size_t kMaxTruths = 8;  // quantities logged from the true state (truth_names())
using StateVector = std::array<double, kMaxStates>;
using ChannelValues = std::array<double, kMaxChannels>;

struct ActuationResult {
  bool clamped = false;  // some channel was beyond its actuator limit
};

class PlantModel {
 public:
  virtual ~PlantModel() = default;

  // Not real-time safe.
  virtual std::string kind() const = 0;
  // What an active constraint means, for the log ("target touched a pole face").
  virtual std::string constraint_message() const = 0;
  virtual std::vector<std::string> state_names() const = 0;
  virtual PlantDescriptor descriptor(const std::string& instance, double sample_rate_hz) const = 0;
  virtual std::size_t state_size() const = 0;
  virtual std::size_t command_size() const = 0;
  virtual std::size_t measurement_size() const = 0;
  // Quantities the log records from the true state (e.g. the target position), in SI.
  virtual std::vector<std::string> truth_names() const = 0;

  // Real-time safe from here on.
  virtual void initial_state(StateVector& x) const noexcept = 0;
  // xdot = f(t, x, held): `held` are the values the actuator hardware holds
  // (e.g. D/A output volts), constant between updates (the zero-order hold).
  virtual void derivatives(double t, const StateVector& x, const ChannelValues& held,
                           StateVector& xdot) const noexcept = 0;
  // Advances x over [t, t + h] with the actuators held: classical RK4 unless a
  // model needs more (events such as Coulomb friction sticking).
  virtual void integrate(double t, double h, const ChannelValues& held, StateVector& x) const noexcept;
  // Applies hard constraints after an integration step (a target at a pole face),
  // or detects a breached limit; returns true while a constraint is active.
  virtual bool constrain(StateVector& x) const noexcept = 0;
  // The sensor chain: raw converter readings of the state at time t_s (sensor
  // noise, where modelled, is a deterministic function of t_s).
  virtual void sense(double t_s, const StateVector& x, std::array<int32_t, kMaxChannels>& counts) const noexcept = 0;
  // The actuator chain: SI commands in, held hardware values and the SI values
  // they realise out (after clamping and D/A quantisation).
  virtual ActuationResult actuate(const ChannelValues& command, ChannelValues& held,
                                  ChannelValues& applied) const noexcept = 0;
  // The safe state (coils off, forces zero).
  virtual void safe_actuation(ChannelValues& held, ChannelValues& applied) const noexcept = 0;
  virtual void truth(double t_s, const StateVector& x, double* out) const noexcept = 0;
  // For linearisation: the actuator chain without clamping or quantisation, and
  // the measured quantities in SI before the A/D quantises them.
  virtual void hold_exact(const ChannelValues& command, ChannelValues& held) const noexcept = 0;
  virtual void sensed_si(const StateVector& x, double* y) const noexcept = 0;

  // States that carry dynamics under the current parameters (a disabled
  // structural mode, an ideal amplifier have none); linearisation keeps only these.
  virtual std::vector<bool> active_states() const { return std::vector<bool>(state_size(), true); }

  // Integration step count per sample period (internal step h = T / substeps).
  virtual int substeps() const noexcept = 0;
};

}  // namespace hilnet
