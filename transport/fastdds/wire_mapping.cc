#include "transport/fastdds/wire_mapping.h"

#include "transport/wire_rules.h"

#include <stdexcept>

namespace hilnet::fastdds {

void to_wire(const Measurement& in, wire::Measurement& out) noexcept {
  out.seq(in.seq);
  out.t_sample_ns(in.t_sample_ns);
  out.count(bounded_count(in.count, kMaxChannels));
  out.counts(in.counts);
  out.applied_count(bounded_count(in.applied_count, kMaxChannels));
  out.applied(in.applied);
  out.applied_seq(in.applied_seq);
  out.applied_controller_id(in.applied_controller_id);
  out.flags(in.flags);
}

void from_wire(const wire::Measurement& in, Measurement& out) noexcept {
  out.seq = in.seq();
  out.t_sample_ns = in.t_sample_ns();
  out.count = bounded_count(in.count(), kMaxChannels);
  out.counts = in.counts();
  out.applied_count = bounded_count(in.applied_count(), kMaxChannels);
  out.applied = in.applied();
  out.applied_seq = in.applied_seq();
  out.applied_controller_id = in.applied_controller_id();
  out.flags = in.flags();
}

void to_wire(const Command& in, wire::Command& out) noexcept {
  out.seq(in.seq);
  out.controller_id(in.controller_id);
  out.strength(in.strength);
  out.count(bounded_count(in.count, kMaxChannels));
  out.values(in.values);
  out.reference_count(bounded_count(in.reference_count, kMaxReferences));
  out.reference(in.reference);
  out.signal_count(bounded_count(in.signal_count, kMaxSignals));
  out.signals(in.signals);
  out.compute_ns(in.compute_ns);
}

void from_wire(const wire::Command& in, Command& out) noexcept {
  out.seq = in.seq();
  out.controller_id = in.controller_id();
  out.strength = in.strength();
  // An oversized count is kept as sent so the plant can reject it by channel count.
  out.count = in.count();
  out.values = in.values();
  out.reference_count = bounded_count(in.reference_count(), kMaxReferences);
  out.reference = in.reference();
  out.signal_count = bounded_count(in.signal_count(), kMaxSignals);
  out.signals = in.signals();
  out.compute_ns = in.compute_ns();
  out.received_ns = 0;
}

void to_wire(const PlantStatus& in, wire::PlantStatus& out) noexcept {
  out.seq(in.seq);
  out.state(static_cast<uint32_t>(in.state));
  out.rejected_commands(in.rejected_commands);
  out.clamped_commands(in.clamped_commands);
  out.stale_commands(in.stale_commands);
  out.watchdog_trips(in.watchdog_trips);
}

void from_wire(const wire::PlantStatus& in, PlantStatus& out) noexcept {
  out.seq = in.seq();
  out.state = static_cast<PlantState>(in.state());
  out.rejected_commands = in.rejected_commands();
  out.clamped_commands = in.clamped_commands();
  out.stale_commands = in.stale_commands();
  out.watchdog_trips = in.watchdog_trips();
}

void to_wire(const Telemetry& in, wire::Telemetry& out) noexcept {
  out.seq(in.seq);
  out.samples_planned(in.samples_planned);
  out.period_s(in.period_s);
  out.state(static_cast<uint32_t>(in.state));
  out.active_controller_id(in.active_controller_id);
  out.deadline_misses(in.deadline_misses);
  out.samples_counted(in.samples_counted);
  out.latency_p50_us(in.latency_p50_us);
  out.latency_p99_us(in.latency_p99_us);
  out.latency_bin_us(in.latency_bin_us);
  out.latency_counts(in.latency_counts);
  out.point_count(bounded_count(in.point_count, kTelemetryPoints));
  out.measured_count(bounded_count(in.measured_count, kTelemetryChannels));
  out.applied_count(bounded_count(in.applied_count, kTelemetryChannels));
  out.reference_count(bounded_count(in.reference_count, kTelemetryChannels));
  out.t_s(in.t_s);
  out.measured(in.measured);
  out.applied(in.applied);
  out.reference(in.reference);
}

void from_wire(const wire::Telemetry& in, Telemetry& out) noexcept {
  out.seq = in.seq();
  out.samples_planned = in.samples_planned();
  out.period_s = in.period_s();
  out.state = static_cast<PlantState>(in.state());
  out.active_controller_id = in.active_controller_id();
  out.deadline_misses = in.deadline_misses();
  out.samples_counted = in.samples_counted();
  out.latency_p50_us = in.latency_p50_us();
  out.latency_p99_us = in.latency_p99_us();
  out.latency_bin_us = in.latency_bin_us();
  out.latency_counts = in.latency_counts();
  out.point_count = bounded_count(in.point_count(), kTelemetryPoints);
  out.measured_count = bounded_count(in.measured_count(), kTelemetryChannels);
  out.applied_count = bounded_count(in.applied_count(), kTelemetryChannels);
  out.reference_count = bounded_count(in.reference_count(), kTelemetryChannels);
  out.t_s = in.t_s();
  out.measured = in.measured();
  out.applied = in.applied();
  out.reference = in.reference();
}

namespace {
wire::ChannelDescriptor channel_to_wire(const ChannelDescriptor& c) {
  wire::ChannelDescriptor w;
  w.name(c.name);
  w.unit(c.unit);
  w.si_per_count(c.si_per_count);
  w.volts_per_count(c.volts_per_count);
  w.offset_counts(c.offset_counts);
  w.min_value(c.min_value);
  w.max_value(c.max_value);
  w.operating_value(c.operating_value);
  return w;
}
ChannelDescriptor channel_from_wire(const wire::ChannelDescriptor& w) {
  return ChannelDescriptor{w.name(), w.unit(), w.si_per_count(), w.volts_per_count(),
                           w.offset_counts(), w.min_value(), w.max_value(), w.operating_value()};
}
}  // namespace

void to_wire(const PlantDescriptor& in, wire::PlantDescriptor& out) {
  out.plant(in.plant);
  out.instance(in.instance);
  out.sample_rate_hz(in.sample_rate_hz);
  out.measurements().clear();
  for (const auto& c : in.measurements) out.measurements().push_back(channel_to_wire(c));
  out.commands().clear();
  for (const auto& c : in.commands) out.commands().push_back(channel_to_wire(c));
}

void from_wire(const wire::PlantDescriptor& in, PlantDescriptor& out) {
  out.plant = in.plant();
  out.instance = in.instance();
  out.sample_rate_hz = in.sample_rate_hz();
  out.measurements.clear();
  for (const auto& c : in.measurements()) out.measurements.push_back(channel_from_wire(c));
  out.commands.clear();
  for (const auto& c : in.commands()) out.commands.push_back(channel_from_wire(c));
}

void to_wire(const ControllerStatus& in, wire::ControllerStatus& out) {
  out.name(in.name);
  out.controller_id(in.controller_id);
  out.role(static_cast<uint32_t>(in.role));
  out.strength(in.strength);
  out.steps(in.steps);
  out.step_p50_us(in.step_p50_us);
  out.step_p99_us(in.step_p99_us);
  out.step_max_us(in.step_max_us);
  out.last_sample_age_s(in.last_sample_age_s);
  out.last_seq(in.last_seq);
  out.request_id(in.request_id);
  out.request_result(in.request_result);
}

void from_wire(const wire::ControllerStatus& in, ControllerStatus& out) {
  out.name = in.name();
  out.controller_id = in.controller_id();
  out.role = role_from_wire(in.role());
  out.strength = in.strength();
  out.steps = in.steps();
  out.step_p50_us = in.step_p50_us();
  out.step_p99_us = in.step_p99_us();
  out.step_max_us = in.step_max_us();
  out.last_sample_age_s = in.last_sample_age_s();
  out.last_seq = in.last_seq();
  out.request_id = in.request_id();
  out.request_result = in.request_result();
}

void to_wire(const ControlRequest& in, wire::ControlRequest& out) {
  out.id(in.id);
  out.target(in.target);
  out.action(static_cast<uint32_t>(in.action));
  out.previous(role_name(in.previous));
  out.args(in.args);
  out.at_seq(in.at_seq);
}

bool from_wire(const wire::ControlRequest& in, ControlRequest& out) {
  if (!action_from_wire(in.action(), out.action)) return false;
  out.id = in.id();
  out.target = in.target();
  try {
    out.previous = parse_role(in.previous());
  } catch (const std::invalid_argument&) {
    return false;
  }
  out.args = in.args();
  out.at_seq = in.at_seq();
  return true;
}

}  // namespace hilnet::fastdds
