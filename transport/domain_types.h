// Domain frames: what plant and controller code exchange. Plain structs, no DDS
// types; transport/ maps them to the wire (idl/hilnet_types.idl).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace hilnet {

constexpr std::size_t kMaxChannels = 16;
constexpr std::size_t kMaxReferences = 8;
constexpr std::size_t kMaxSignals = 4;
constexpr uint64_t kNoSeq = std::numeric_limits<uint64_t>::max();

enum MeasurementFlags : uint32_t {
  kFlagSafeState = 1u << 0,
  kFlagContact = 1u << 1,
  // Not a sample: traffic before t_0 that exercises every path once (first
  // writes on a new Fast DDS connection take milliseconds). Controllers answer
  // it with a Command whose seq is kNoSeq and do not step.
  kFlagWarmup = 1u << 2,
};

struct Measurement {
  uint64_t seq = 0;
  int64_t t_sample_ns = 0;
  uint32_t count = 0;
  std::array<int32_t, kMaxChannels> counts{};
  uint32_t applied_count = 0;
  std::array<double, kMaxChannels> applied{};
  uint64_t applied_seq = kNoSeq;
  uint32_t applied_controller_id = 0;  // who sent the command being applied (0: none yet)
  uint32_t flags = 0;
};

struct Command {
  uint64_t seq = 0;  // the measurement this answers
  uint32_t controller_id = 0;
  uint32_t strength = 0;  // ownership strength: the plant applies the strongest live controller's commands
  uint32_t count = 0;
  std::array<double, kMaxChannels> values{};
  uint32_t reference_count = 0;
  std::array<double, kMaxReferences> reference{};
  // Controller internals for the record, logged by the plant per sample
  // (sliding control: sliding variable s, boundary layer Phi, k-bar, effort u).
  uint32_t signal_count = 0;
  std::array<double, kMaxSignals> signals{};
  int64_t compute_ns = 0;
  // Not on the wire: when the transport received it (CLOCK_MONOTONIC), where
  // it takes commands on its receive thread (DdsWake::kListener); 0: the
  // taker's own clock says.
  int64_t received_ns = 0;
};

struct ChannelDescriptor {
  std::string name;
  std::string unit;
  double si_per_count = 1.0;
  double volts_per_count = 1.0;
  double offset_counts = 0.0;
  double min_value = 0.0;
  double max_value = 0.0;
  double operating_value = 0.0;
};

struct PlantDescriptor {
  std::string plant;
  std::string instance;
  double sample_rate_hz = 0.0;
  std::vector<ChannelDescriptor> measurements;
  std::vector<ChannelDescriptor> commands;
};

// What differs between two descriptors ("" when none), e.g.
// "measurements[0].si_per_count: 2e-06, expected 1.5e-09". Not real-time safe.
inline std::string descriptor_difference(const PlantDescriptor& got, const PlantDescriptor& expected) {
  auto num = [](double v) {
    std::ostringstream os;
    os.precision(10);
    os << v;
    return os.str();
  };
  if (got.plant != expected.plant) return "plant: '" + got.plant + "', expected '" + expected.plant + "'";
  if (got.instance != expected.instance) return "instance: '" + got.instance + "', expected '" + expected.instance + "'";
  if (got.sample_rate_hz != expected.sample_rate_hz) {
    return "sample_rate_hz: " + num(got.sample_rate_hz) + ", expected " + num(expected.sample_rate_hz);
  }
  for (const auto& [what, a, b] : {std::tuple{"measurements", &got.measurements, &expected.measurements},
                                  std::tuple{"commands", &got.commands, &expected.commands}}) {
    if (a->size() != b->size()) return std::string(what) + ": " + std::to_string(a->size()) + " channels, expected " + std::to_string(b->size());
    for (std::size_t i = 0; i < a->size(); ++i) {
      const ChannelDescriptor &x = (*a)[i], &y = (*b)[i];
      const std::string at = std::string(what) + "[" + std::to_string(i) + "].";
      if (x.name != y.name || x.unit != y.unit) return at + "name: '" + x.name + "' [" + x.unit + "], expected '" + y.name + "' [" + y.unit + "]";
      for (const auto& [field, p, q] : {std::tuple{"si_per_count", x.si_per_count, y.si_per_count},
                                        std::tuple{"volts_per_count", x.volts_per_count, y.volts_per_count},
                                        std::tuple{"offset_counts", x.offset_counts, y.offset_counts},
                                        std::tuple{"min_value", x.min_value, y.min_value},
                                        std::tuple{"max_value", x.max_value, y.max_value},
                                        std::tuple{"operating_value", x.operating_value, y.operating_value}}) {
        if (p != q) return at + field + ": " + num(p) + ", expected " + num(q);
      }
    }
  }
  return "";
}

enum class PlantState : uint32_t { kStarting = 0, kRunning = 1, kSafe = 2, kFinished = 3 };

struct PlantStatus {
  uint64_t seq = 0;
  PlantState state = PlantState::kStarting;
  uint64_t rejected_commands = 0;
  uint64_t clamped_commands = 0;
  uint64_t stale_commands = 0;
  uint64_t watchdog_trips = 0;
};

// The plant's own view of its loop for a scope (idl/hilnet_types.idl, Telemetry).
constexpr std::size_t kTelemetryPoints = 32;
constexpr std::size_t kTelemetryChannels = 8;
constexpr std::size_t kLatencyBins = 32;
struct Telemetry {
  uint64_t seq = 0;
  uint64_t samples_planned = 0;
  double period_s = 0.0;
  PlantState state = PlantState::kStarting;
  uint32_t active_controller_id = 0;
  uint64_t deadline_misses = 0;
  uint64_t samples_counted = 0;
  double latency_p50_us = 0.0;
  double latency_p99_us = 0.0;
  double latency_bin_us = 0.0;
  std::array<uint32_t, kLatencyBins> latency_counts{};
  uint32_t point_count = 0;  // every count below is bounded by its array on the way in
  uint32_t measured_count = 0;
  uint32_t applied_count = 0;
  uint32_t reference_count = 0;
  std::array<double, kTelemetryPoints> t_s{};
  std::array<double, kTelemetryPoints * kTelemetryChannels> measured{};  // [point * kTelemetryChannels + channel]
  std::array<double, kTelemetryPoints * kTelemetryChannels> applied{};
  std::array<double, kTelemetryPoints * kTelemetryChannels> reference{};
};

// What a controller does with the plant's measurements: a shadow computes
// silently; a standby publishes at a lower ownership strength, tracking what
// the plant applies, ready to take over; the active one is in control.
enum class ControllerRole : uint32_t { kShadow = 0, kStandby = 1, kActive = 2, kExiting = 3 };

inline const char* role_name(ControllerRole r) noexcept {
  switch (r) {
    case ControllerRole::kShadow: return "shadow";
    case ControllerRole::kStandby: return "standby";
    case ControllerRole::kActive: return "active";
    case ControllerRole::kExiting: return "exiting";
  }
  return "?";
}

// Not real-time safe; throws std::invalid_argument naming the word.
inline ControllerRole parse_role(const std::string& word) {
  for (auto r : {ControllerRole::kShadow, ControllerRole::kStandby, ControllerRole::kActive, ControllerRole::kExiting}) {
    if (word == role_name(r)) return r;
  }
  throw std::invalid_argument("'" + word + "' is not a controller role (shadow, standby, active, exiting)");
}

struct ControllerStatus {
  std::string name;
  uint32_t controller_id = 0;
  ControllerRole role = ControllerRole::kShadow;
  uint32_t strength = 0;
  uint64_t steps = 0;
  double step_p50_us = 0.0, step_p99_us = 0.0, step_max_us = 0.0;
  double last_sample_age_s = -1.0;
  uint64_t last_seq = kNoSeq;
  uint64_t request_id = 0;
  std::string request_result;
};

struct ControlRequest {
  enum class Action : uint32_t { kActivate = 0, kStandby = 1, kShadow = 2, kExit = 3, kSet = 4 };
  uint64_t id = 0;
  std::string target;
  Action action = Action::kActivate;
  ControllerRole previous = ControllerRole::kStandby;  // activate: what the active one becomes
  std::string args;                                   // set: "key=value ..."
  uint64_t at_seq = 0;                                // effective at this sample
};

// activate's args: "" or "bumpless=on" (the controller's own setting), or
// kActivateCold (take over as constructed, unblended). Every controller
// checks them, the ones handing over too: a request one refuses, none acts on.
constexpr const char* kActivateCold = "bumpless=off";
inline bool activate_args_valid(const std::string& args) noexcept {
  return args.empty() || args == "bumpless=on" || args == kActivateCold;
}

inline const char* action_name(ControlRequest::Action a) noexcept {
  switch (a) {
    case ControlRequest::Action::kActivate: return "activate";
    case ControlRequest::Action::kStandby: return "standby";
    case ControlRequest::Action::kShadow: return "shadow";
    case ControlRequest::Action::kExit: return "exit";
    case ControlRequest::Action::kSet: return "set";
  }
  return "?";
}

// The action a word names (as action_name writes it); false if none.
inline bool parse_action(const std::string& word, ControlRequest::Action& out) noexcept {
  for (auto a : {ControlRequest::Action::kActivate, ControlRequest::Action::kStandby, ControlRequest::Action::kShadow,
                 ControlRequest::Action::kExit, ControlRequest::Action::kSet}) {
    if (word == action_name(a)) {
      out = a;
      return true;
    }
  }
  return false;
}

}  // namespace hilnet
