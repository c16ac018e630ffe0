#include "transport/cyclonedds/wire_mapping.h"

#include "transport/wire_rules.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace hilnet::cyclonedds {

namespace {

// The C types hold char*; a write only reads them.
char* text(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string text(const char* s) { return s != nullptr ? std::string(s) : std::string(); }

template <typename T, std::size_t N>
void copy_array(const T (&in)[N], std::array<T, N>& out) noexcept {
  std::copy(std::begin(in), std::end(in), out.begin());
}
template <typename T, std::size_t N>
void copy_array(const std::array<T, N>& in, T (&out)[N]) noexcept {
  std::copy(in.begin(), in.end(), std::begin(out));
}

hilnet_wire_ChannelDescriptor channel_to_wire(const ChannelDescriptor& c) {
  return hilnet_wire_ChannelDescriptor{text(c.name),       text(c.unit),      c.si_per_count,   c.volts_per_count,
                                       c.offset_counts,    c.min_value,       c.max_value,      c.operating_value};
}

ChannelDescriptor channel_from_wire(const hilnet_wire_ChannelDescriptor& w) {
  return ChannelDescriptor{text(w.name),     text(w.unit),    w.si_per_count, w.volts_per_count,
                           w.offset_counts,  w.min_value,     w.max_value,    w.operating_value};
}

void channels_from_wire(const dds_sequence_hilnet_wire_ChannelDescriptor& in, std::vector<ChannelDescriptor>& out) {
  out.clear();
  // Cyclone refuses a sequence longer than its bound (16) on the wire; bounded here too.
  const uint32_t n = in._buffer != nullptr ? bounded_count(in._length, kMaxChannels) : 0;
  for (uint32_t i = 0; i < n; ++i) out.push_back(channel_from_wire(in._buffer[i]));
}

}  // namespace

void to_wire(const Measurement& in, hilnet_wire_Measurement& out) noexcept {
  out.seq = in.seq;
  out.t_sample_ns = in.t_sample_ns;
  out.count = bounded_count(in.count, kMaxChannels);
  copy_array(in.counts, out.counts);
  out.applied_count = bounded_count(in.applied_count, kMaxChannels);
  copy_array(in.applied, out.applied);
  out.applied_seq = in.applied_seq;
  out.applied_controller_id = in.applied_controller_id;
  out.flags = in.flags;
}

void from_wire(const hilnet_wire_Measurement& in, Measurement& out) noexcept {
  out.seq = in.seq;
  out.t_sample_ns = in.t_sample_ns;
  out.count = bounded_count(in.count, kMaxChannels);
  copy_array(in.counts, out.counts);
  out.applied_count = bounded_count(in.applied_count, kMaxChannels);
  copy_array(in.applied, out.applied);
  out.applied_seq = in.applied_seq;
  out.applied_controller_id = in.applied_controller_id;
  out.flags = in.flags;
}

void to_wire(const Command& in, hilnet_wire_Command& out) noexcept {
  out.seq = in.seq;
  out.controller_id = in.controller_id;
  out.strength = in.strength;
  out.count = bounded_count(in.count, kMaxChannels);
  copy_array(in.values, out.values);
  out.reference_count = bounded_count(in.reference_count, kMaxReferences);
  copy_array(in.reference, out.reference);
  out.signal_count = bounded_count(in.signal_count, kMaxSignals);
  copy_array(in.signals, out.signals);
  out.compute_ns = in.compute_ns;
}

void from_wire(const hilnet_wire_Command& in, Command& out) noexcept {
  out.seq = in.seq;
  out.controller_id = in.controller_id;
  out.strength = in.strength;
  // An oversized count is kept as sent so the plant can reject it by channel count.
  out.count = in.count;
  copy_array(in.values, out.values);
  out.reference_count = bounded_count(in.reference_count, kMaxReferences);
  copy_array(in.reference, out.reference);
  out.signal_count = bounded_count(in.signal_count, kMaxSignals);
  copy_array(in.signals, out.signals);
  out.compute_ns = in.compute_ns;
  out.received_ns = 0;
}

void to_wire(const Telemetry& in, hilnet_wire_Telemetry& out) noexcept {
  out.seq = in.seq;
  out.samples_planned = in.samples_planned;
  out.period_s = in.period_s;
  out.state = static_cast<uint32_t>(in.state);
  out.active_controller_id = in.active_controller_id;
  out.deadline_misses = in.deadline_misses;
  out.samples_counted = in.samples_counted;
  out.latency_p50_us = in.latency_p50_us;
  out.latency_p99_us = in.latency_p99_us;
  out.latency_bin_us = in.latency_bin_us;
  copy_array(in.latency_counts, out.latency_counts);
  out.point_count = bounded_count(in.point_count, kTelemetryPoints);
  out.measured_count = bounded_count(in.measured_count, kTelemetryChannels);
  out.applied_count = bounded_count(in.applied_count, kTelemetryChannels);
  out.reference_count = bounded_count(in.reference_count, kTelemetryChannels);
  copy_array(in.t_s, out.t_s);
  copy_array(in.measured, out.measured);
  copy_array(in.applied, out.applied);
  copy_array(in.reference, out.reference);
}

void from_wire(const hilnet_wire_Telemetry& in, Telemetry& out) noexcept {
  out.seq = in.seq;
  out.samples_planned = in.samples_planned;
  out.period_s = in.period_s;
  out.state = static_cast<PlantState>(in.state);
  out.active_controller_id = in.active_controller_id;
  out.deadline_misses = in.deadline_misses;
  out.samples_counted = in.samples_counted;
  out.latency_p50_us = in.latency_p50_us;
  out.latency_p99_us = in.latency_p99_us;
  out.latency_bin_us = in.latency_bin_us;
  copy_array(in.latency_counts, out.latency_counts);
  out.point_count = bounded_count(in.point_count, kTelemetryPoints);
  out.measured_count = bounded_count(in.measured_count, kTelemetryChannels);
  out.applied_count = bounded_count(in.applied_count, kTelemetryChannels);
  out.reference_count = bounded_count(in.reference_count, kTelemetryChannels);
  copy_array(in.t_s, out.t_s);
  copy_array(in.measured, out.measured);
  copy_array(in.applied, out.applied);
  copy_array(in.reference, out.reference);
}

void to_wire(const PlantStatus& in, hilnet_wire_PlantStatus& out) noexcept {
  out.seq = in.seq;
  out.state = static_cast<uint32_t>(in.state);
  out.rejected_commands = in.rejected_commands;
  out.clamped_commands = in.clamped_commands;
  out.stale_commands = in.stale_commands;
  out.watchdog_trips = in.watchdog_trips;
}

void from_wire(const hilnet_wire_PlantStatus& in, PlantStatus& out) noexcept {
  out.seq = in.seq;
  out.state = static_cast<PlantState>(in.state);
  out.rejected_commands = in.rejected_commands;
  out.clamped_commands = in.clamped_commands;
  out.stale_commands = in.stale_commands;
  out.watchdog_trips = in.watchdog_trips;
}

void to_wire(const PlantDescriptor& in, hilnet_wire_PlantDescriptor& out,
             std::vector<hilnet_wire_ChannelDescriptor>& channels) {
  channels.clear();
  for (const auto& c : in.measurements) channels.push_back(channel_to_wire(c));
  for (const auto& c : in.commands) channels.push_back(channel_to_wire(c));
  const auto m = static_cast<uint32_t>(in.measurements.size());
  const auto n = static_cast<uint32_t>(in.commands.size());
  out.plant = text(in.plant);
  out.instance = text(in.instance);
  out.sample_rate_hz = in.sample_rate_hz;
  out.measurements = {m, m, channels.data(), false};
  out.commands = {n, n, channels.data() + m, false};
}

void from_wire(const hilnet_wire_PlantDescriptor& in, PlantDescriptor& out) {
  out.plant = text(in.plant);
  out.instance = text(in.instance);
  out.sample_rate_hz = in.sample_rate_hz;
  channels_from_wire(in.measurements, out.measurements);
  channels_from_wire(in.commands, out.commands);
}

void to_wire(const ControllerStatus& in, hilnet_wire_ControllerStatus& out) {
  out.name = text(in.name);
  out.controller_id = in.controller_id;
  out.role = static_cast<uint32_t>(in.role);
  out.strength = in.strength;
  out.steps = in.steps;
  out.step_p50_us = in.step_p50_us;
  out.step_p99_us = in.step_p99_us;
  out.step_max_us = in.step_max_us;
  out.last_sample_age_s = in.last_sample_age_s;
  out.last_seq = in.last_seq;
  out.request_id = in.request_id;
  out.request_result = text(in.request_result);
}

void from_wire(const hilnet_wire_ControllerStatus& in, ControllerStatus& out) {
  out.name = text(in.name);
  out.controller_id = in.controller_id;
  out.role = role_from_wire(in.role);
  out.strength = in.strength;
  out.steps = in.steps;
  out.step_p50_us = in.step_p50_us;
  out.step_p99_us = in.step_p99_us;
  out.step_max_us = in.step_max_us;
  out.last_sample_age_s = in.last_sample_age_s;
  out.last_seq = in.last_seq;
  out.request_id = in.request_id;
  out.request_result = text(in.request_result);
}

void to_wire(const ControlRequest& in, hilnet_wire_ControlRequest& out) {
  out.id = in.id;
  out.target = text(in.target);
  out.action = static_cast<uint32_t>(in.action);
  out.previous = const_cast<char*>(role_name(in.previous));
  out.args = text(in.args);
  out.at_seq = in.at_seq;
}

bool from_wire(const hilnet_wire_ControlRequest& in, ControlRequest& out) {
  if (!action_from_wire(in.action, out.action)) return false;
  out.id = in.id;
  out.target = text(in.target);
  try {
    out.previous = parse_role(text(in.previous));
  } catch (const std::invalid_argument&) {
    return false;
  }
  out.args = text(in.args);
  out.at_seq = in.at_seq;
  return true;
}

}  // namespace hilnet::cyclonedds
