// One plant's control law behind the ControllerCore: converter counts in, SI
// commands out. Construction (configure) may allocate and throw; step() and
// initialize_bumpless() are real-time safe and never allocate.
#pragma once

#include "transport/domain_types.h"

#include <array>
#include <cstddef>
#include <string>

namespace hilnet {

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  virtual void step(const Measurement& m, Command& out) noexcept = 0;
  // Take over from what the plant applies now (from rest before any controller acted).
  virtual void initialize_bumpless(const Measurement& m) noexcept = 0;
  // Whether initialize_bumpless matches the law's state to the applied values
  // (lead-lag, LQG: their integrating states). A law without such state
  // (sliding control: position history only) takes over warm instead.
  virtual bool initializes_from_applied() const noexcept { return true; }
  // Real-time safe: another controller is in control and the plant applied
  // m.applied for sample m.applied_seq. A law that conditions on them keeps
  // the state it computes from the measurements and corrects the rest so it
  // would have produced the applied values (back-calculation): taking over,
  // it then continues as the old controller's loop would have. Default:
  // initialize_bumpless, which restarts the law from rest on those values.
  virtual void track_applied(const Measurement& m) noexcept { initialize_bumpless(m); }
  virtual bool conditions_on_applied() const noexcept { return false; }
  // Real-time safe: new parameters of the same law take over from `previous`
  // at a sample boundary (live tuning), keeping its state; false when it
  // cannot, and the loop initialises from the applied values instead.
  virtual bool continue_from(const ControlLaw& /*previous*/) noexcept { return false; }
  // Why the law can no longer step (a user's law raised, or returned a wrong
  // shape); empty while it can. The loop stops on it without publishing that
  // sample's command, and the plant's watchdog puts the plant safe.
  virtual const std::string& failure() const noexcept {
    static const std::string none;
    return none;
  }
};

}  // namespace hilnet

namespace hilnet {

// Counts to SI for every measurement channel, and the command limits, from
// the plant's descriptor.
struct ChannelScaling {
  std::array<double, kMaxChannels> si_per_count{}, offset_counts{};
  std::array<double, kMaxChannels> command_min{}, command_max{};
  std::size_t measurements = 0, commands = 0;

  explicit ChannelScaling(const PlantDescriptor& d) : measurements(d.measurements.size()), commands(d.commands.size()) {
    for (std::size_t j = 0; j < measurements && j < kMaxChannels; ++j) {
      si_per_count[j] = d.measurements[j].si_per_count;
      offset_counts[j] = d.measurements[j].offset_counts;
    }
    for (std::size_t j = 0; j < commands && j < kMaxChannels; ++j) {
      command_min[j] = d.commands[j].min_value;
      command_max[j] = d.commands[j].max_value;
    }
  }
  double si(const Measurement& m, std::size_t j) const noexcept {
    return (static_cast<double>(m.counts[j]) - offset_counts[j]) * si_per_count[j];
  }
  double clamp(std::size_t j, double v) const noexcept {
    return v < command_min[j] ? command_min[j] : v > command_max[j] ? command_max[j] : v;
  }
};

}  // namespace hilnet
