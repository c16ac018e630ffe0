// A control law of the user's own, in SI units: what a controller plugin
// (a shared library built outside hilnet, docs/extending.md) implements, and
// what hilnet's Python controllers are adapted to. hilnet turns converter
// counts into SI, evaluates the scenario's reference, clamps the commands to
// the plant's limits and does the roles (active, standby, shadow, swap).
//
// This header is installed (`./hilnet install`); a change to anything a
// plugin sees here bumps HILNET_PLUGIN_ABI_VERSION, and hilnet refuses a
// plugin built against another version.
#pragma once

#include "common/config_node.h"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#define HILNET_PLUGIN_ABI_VERSION 1u

namespace hilnet {

// One measurement or command channel of the plant, from its descriptor.
struct UserChannel {
  std::string name;  // e.g. "position", "coil1_current"
  std::string unit;  // SI: "m", "A", "N", "rad"
  double min_value = 0.0, max_value = 0.0;  // commands: the limits hilnet clamps to
  double operating_value = 0.0;             // commands: the value at the operating point (bias)
};

// What a law is designed against; given to its constructor.
struct UserLawContext {
  std::string plant;  // bearing | stepper | stage, or a plant plugin's kind()
  double sample_rate_hz = 0.0;
  std::vector<UserChannel> measurements, commands;
  std::size_t references = 0;  // set points per sample: 1, or 6 for the stage's axes
};

// One sample, in SI units.
struct UserLawSample {
  uint64_t seq = 0;
  double t_s = 0.0;                       // the sample's emulated time
  std::span<const double> measurements;   // one per context.measurements
  std::span<const double> reference;      // the set point(s) at t_s
  std::span<const double> applied;        // what the plant applies now (empty before any controller acted)
};

class UserLaw {
 public:
  virtual ~UserLaw() = default;
  // Every sample: one command per context.commands. An exception stops the
  // controller (the plant's watchdog then puts it safe) with its message.
  virtual void step(const UserLawSample& sample, std::span<double> commands) = 0;
  // Taking control (start, swap, failover): continue from `sample.applied`.
  virtual void reset(const UserLawSample& /*sample*/) {}
  // Live tuning (`hilnet control set`): this law was built with the new
  // parameters; take the running one's state and return true, or return
  // false and hilnet calls reset() instead.
  virtual bool continue_from(const UserLaw& /*running*/) { return false; }
};

}  // namespace hilnet

// What a plugin exports (HILNET_CONTROLLER_PLUGIN writes both).
extern "C" {
// HILNET_PLUGIN_ABI_VERSION of the headers the plugin was built against.
using hilnet_plugin_abi_version_fn = uint32_t();
// A new law. `params` is the controller file's `params:` mapping: read it with
// ConfigNode's getters (they range-check and name the file and key in their
// one-line errors) and call params.finish() to refuse unknown keys.
using hilnet_plugin_create_fn = hilnet::UserLaw*(hilnet::ConfigNode params, const hilnet::UserLawContext& context);
}

// In one source file of the plugin: HILNET_CONTROLLER_PLUGIN(MyLaw), where
// MyLaw derives from hilnet::UserLaw and has MyLaw(ConfigNode, const UserLawContext&).
#define HILNET_CONTROLLER_PLUGIN(LawClass)                                                          \
  extern "C" __attribute__((visibility("default"))) uint32_t hilnet_plugin_abi_version() {          \
    return HILNET_PLUGIN_ABI_VERSION;                                                               \
  }                                                                                                 \
  extern "C" __attribute__((visibility("default"))) hilnet::UserLaw* hilnet_plugin_create(          \
      hilnet::ConfigNode params, const hilnet::UserLawContext& context) {                           \
    return new LawClass(params, context);                                                           \
  }
