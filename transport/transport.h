// The Transport interface, split into the plant's and the controller's side.
// Every method says whether it may be called from the loop thread.
#pragma once

#include "transport/dds_options.h"
#include "transport/domain_types.h"

#include <cstdint>
#include <variant>

namespace hilnet {

class PlantEndpoint {
 public:
  virtual ~PlantEndpoint() = default;
  // Not real-time safe. Reliable, transient local: late joiners get it.
  virtual void publish_descriptor(const PlantDescriptor& d) = 0;
  // Not real-time safe (reliable); called on state changes only.
  virtual void publish_status(const PlantStatus& s) = 0;
  // Not real-time safe: blocks until `expected` controllers have both their
  // command writer and measurement reader matched, or the timeout passes.
  // Returns how many were matched by then (a bus without matching: 0 or 1).
  virtual int wait_for_controllers(int expected, double timeout_s) = 0;

  // Real-time safe.
  virtual void publish_measurement(const Measurement& m) noexcept = 0;
  // Real-time safe: the oldest pending command; false when none is pending.
  virtual bool take_command(Command& c) noexcept = 0;
  // Real-time safe: blocks until a command may be pending or the absolute
  // CLOCK_MONOTONIC deadline passes; true when woken by data.
  virtual bool wait_command(int64_t deadline_ns) noexcept = 0;
  // Not real-time safe: remote participants the transport's security refused
  // (0 without security).
  virtual uint64_t participants_refused() const { return 0; }
  // Not real-time safe; called from a thread of its own, beside the loop. A
  // transport with no room for it (a CAN bus) drops it.
  virtual void publish_telemetry(const Telemetry& /*t*/) {}
};

// The listener path's receiver of measurements (DdsWake::kListener).
class MeasurementHandler {
 public:
  virtual ~MeasurementHandler() = default;
  // Called on the transport's receive thread, one measurement at a time, in
  // arrival order. Real-time safe.
  virtual void on_measurement(const Measurement& m) noexcept = 0;
};

class ControllerEndpoint {
 public:
  virtual ~ControllerEndpoint() = default;
  // Not real-time safe.
  virtual bool read_descriptor(PlantDescriptor& d, double timeout_s) = 0;

  // Real-time safe.
  virtual void publish_command(const Command& c) noexcept = 0;
  // Real-time safe: the newest measurement, dropping older ones, or, where the
  // transport delivers every measurement (Fast DDS in lockstep), the next one
  // in order; false when none.
  virtual bool take_measurement(Measurement& m) noexcept = 0;
  virtual bool wait_measurement(int64_t deadline_ns) noexcept = 0;
  // Not real-time safe. Where the options ask for the listener path, from now
  // on every measurement goes to `handler` on the receive thread (and
  // take_measurement has none); null detaches, and no call is under way once
  // this returns. False: this transport has no listener path (the loop
  // thread takes and waits as before).
  virtual bool deliver_measurements_to(MeasurementHandler* /*handler*/) { return false; }
  // Real-time safe: the newest plant status if one arrived since the last call.
  virtual bool take_status(PlantStatus& s) noexcept = 0;
  // Not real-time safe: the descriptor read last is the plant's (it matched
  // the run's configuration); from now on measurements and statuses are taken
  // only from the participant that wrote it, and others are counted and dropped.
  virtual void pin_plant() {}
  // Measurements and statuses dropped because another participant wrote them.
  virtual uint64_t foreign_samples() const noexcept { return 0; }

  // Not real-time safe: the controller's control thread calls these.
  virtual void publish_controller_status(const ControllerStatus& s) = 0;
  // The oldest pending operator request; false when none (malformed ones are skipped).
  virtual bool take_control_request(ControlRequest& r) = 0;
  // Statuses of this plant's controllers (this one's own included).
  virtual bool take_controller_status(ControllerStatus& s) = 0;
  // Throws std::runtime_error when the middleware refuses.
  virtual void set_ownership_strength(uint32_t strength) = 0;
  // Not real-time safe: remote participants the transport's security refused
  // (0 without security).
  virtual uint64_t participants_refused() const { return 0; }
};

// What `hilnet control` and `hilnet scope` use: requests out; controller
// statuses, the plant's descriptor and its telemetry in (never the periodic
// topics, whose writers would pay for one more reader). Not real-time safe.
class OperatorEndpoint {
 public:
  virtual ~OperatorEndpoint() = default;
  // Waits up to timeout_s for at least `readers` controllers to be matched,
  // publishes, and waits for them to acknowledge; false on timeout, or when
  // this endpoint was made read-only.
  virtual bool publish_request(const ControlRequest& r, int readers, double timeout_s) = 0;
  virtual bool take_controller_status(ControllerStatus& s) = 0;
  // The oldest pending telemetry message; false when none.
  virtual bool take_telemetry(Telemetry& t) = 0;
  // The plant's descriptor if one arrived since the last call.
  virtual bool take_descriptor(PlantDescriptor& d) = 0;
};

// One topic of a plant, read only, as `hilnet echo` prints it: every sample
// the middleware delivers to an ordinary reader of that topic (for commands,
// the owning controller's: the plant's own reader is exclusive too). Not
// real-time safe; a reader on a periodic topic costs its writer one more
// delivery a sample while it lives.
using TopicSample = std::variant<Measurement, Command, PlantDescriptor, PlantStatus, ControllerStatus, ControlRequest, Telemetry>;

// The topics whose channels only the plant's descriptor names.
inline bool named_by_descriptor(TopicKind kind) {
  return kind == TopicKind::kMeasurement || kind == TopicKind::kCommand || kind == TopicKind::kTelemetry;
}

class TopicTap {
 public:
  virtual ~TopicTap() = default;
  // The oldest pending sample; false when none.
  virtual bool take(TopicSample& sample) = 0;
  // On a topic named_by_descriptor, the plant's descriptor if one arrived
  // since the last call; false otherwise.
  virtual bool take_descriptor(PlantDescriptor& d) = 0;
  // Blocks up to timeout_s for a sample to arrive (false on timeout).
  virtual bool wait(double timeout_s) = 0;
};

}  // namespace hilnet
