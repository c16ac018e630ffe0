#include "transport/socketcan/can_frame_layout.h"

#include "transport/socketcan/can_bus_timing.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace hilnet::can {

uint8_t crc8_sae_j1850(const uint8_t* data, int n, uint8_t init) noexcept {
  uint8_t crc = init;
  for (int i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = static_cast<uint8_t>(crc & 0x80 ? (crc << 1) ^ 0x1D : crc << 1);
  }
  return static_cast<uint8_t>(crc ^ 0xFF);
}

uint8_t crc8(uint32_t id, const uint8_t* data, int n) noexcept {
  const uint8_t id_bytes[2] = {static_cast<uint8_t>(id & 0xFF), static_cast<uint8_t>((id >> 8) & 0xFF)};
  // The register carries on from the ID into the payload: undo the final xor in between.
  const uint8_t after_id = static_cast<uint8_t>(crc8_sae_j1850(id_bytes, 2) ^ 0xFF);
  return crc8_sae_j1850(data, n, after_id);
}

bool crc_ok(const Frame& f) noexcept { return f.len > 0 && crc8(f.id, f.data.data(), f.len - 1) == f.data[f.len - 1]; }

FrameId classify(uint32_t id, uint32_t base_id) noexcept {
  if (id < base_id || id > base_id + 0x3F) return {};
  const uint32_t off = id - base_id;
  auto node_range = [&](uint32_t first, FrameKind kind) -> FrameId {
    const uint32_t n = off - first;
    return n >= 1 && n <= kMaxNodes ? FrameId{kind, n} : FrameId{};
  };
  switch (off) {
    case kNmtOffset: return {FrameKind::kNmt, 0};
    case kDescriptorOffset: return {FrameKind::kDescriptor, 0};
    case kPlantStatusOffset: return {FrameKind::kPlantStatus, 0};
    case kMeasurementOffset: return {FrameKind::kMeasurement, 0};
    case kWarmupMeasurementOffset: return {FrameKind::kWarmupMeasurement, 0};
    default: break;
  }
  if (off >= kHelloOffset) return node_range(kHelloOffset, FrameKind::kHello);
  if (off >= kHeartbeatOffset) return node_range(kHeartbeatOffset, FrameKind::kHeartbeat);
  if (off >= kWarmupAnswerOffset) return node_range(kWarmupAnswerOffset, FrameKind::kWarmupAnswer);
  if (off >= kCommandOffset) return node_range(kCommandOffset, FrameKind::kCommand);
  return {};
}

std::string node_name(uint32_t node) { return "node" + std::to_string(node); }

uint8_t plant_kind_code(const std::string& kind) noexcept {
  return kind == "bearing" ? 1 : kind == "stepper" ? 2 : kind == "stage" ? 3 : 0;
}

std::string plant_kind_name(uint8_t code) {
  switch (code) {
    case 1: return "bearing";
    case 2: return "stepper";
    case 3: return "stage";
    default: return "unknown plant " + std::to_string(code);
  }
}

uint64_t restore_seq(uint8_t low, uint64_t newest) noexcept {
  if (newest == kNoSeq) return low;
  const uint64_t base = newest & ~uint64_t{0xFF};
  uint64_t best = base | low;
  // The candidates one wrap either side; the nearest wins.
  for (const uint64_t c : {best + 256, best >= 256 ? best - 256 : best}) {
    const uint64_t d_best = best > newest ? best - newest : newest - best;
    const uint64_t d_c = c > newest ? c - newest : newest - c;
    if (d_c < d_best) best = c;
  }
  return best;
}

double wire_quantum(const ChannelDescriptor& c) noexcept {
  if (c.si_per_count > 0.0) return c.si_per_count;
  return std::fmax(std::fabs(c.min_value), std::fabs(c.max_value)) / 32767.0;
}

int wire_bytes(const ChannelDescriptor& c) noexcept {
  const double q = wire_quantum(c);
  return std::round(c.min_value / q) >= -32768.0 && std::round(c.max_value / q) <= 32767.0 ? 2 : 4;
}

namespace {

void put(uint8_t* p, int64_t v, int width) noexcept {
  for (int i = 0; i < width; ++i) p[i] = static_cast<uint8_t>((static_cast<uint64_t>(v) >> (8 * i)) & 0xFF);
}

int64_t get(const uint8_t* p, int width) noexcept {
  uint64_t v = 0;
  for (int i = 0; i < width; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  if (width == 2) return static_cast<int16_t>(v);
  return static_cast<int32_t>(v);
}

int frame_len(int payload, bool fd) { return fd ? fd_padded_length(payload) : payload; }

// An ownership strength in the one byte the bus gives it, saturated.
uint8_t strength_byte(uint32_t strength) { return static_cast<uint8_t>(strength > 255 ? 255 : strength); }

}  // namespace

FrameLayout::FrameLayout(const PlantDescriptor& d, uint32_t base_id, bool fd)
    : base_id_(base_id), fd_(fd), kind_(plant_kind_code(d.plant)),
      rate_hz_(static_cast<uint16_t>(std::lround(d.sample_rate_hz))), n_meas_(d.measurements.size()),
      n_cmd_(d.commands.size()) {
  if (base_id % 0x40 != 0 || base_id + 0x3F > 0x7FF) throw std::invalid_argument("can.base_id: must be a multiple of 0x40 below 0x7C0");
  if (n_meas_ > kMaxChannels || n_cmd_ > kMaxChannels) throw std::invalid_argument("can: too many channels");
  int meas = 2, cmd = 3;  // seq + crc; seq + strength + crc
  for (std::size_t j = 0; j < n_meas_; ++j) {
    meas_width_[j] = static_cast<uint8_t>(wire_bytes(d.measurements[j]));
    meas += meas_width_[j];
  }
  for (std::size_t j = 0; j < n_cmd_; ++j) {
    cmd_si_per_code_[j] = wire_quantum(d.commands[j]);
    cmd_width_[j] = static_cast<uint8_t>(wire_bytes(d.commands[j]));
    cmd += cmd_width_[j];
  }
  const int limit = fd ? 64 : 8;
  for (const auto& [message, bytes] : {std::pair<const char*, int>{"measurement", meas}, {"command", cmd}}) {
    if (bytes > limit) {
      throw std::invalid_argument("can: the " + d.plant + "'s " + message + " needs " + std::to_string(bytes) + " bytes, more than one " +
                                  (fd ? "CAN FD" : "classical CAN (set can.fd: true)") + " frame holds");
    }
  }
  measurement_len_ = meas;
  command_len_ = cmd;
}

void FrameLayout::pack_measurement(const Measurement& m, Frame& f) const noexcept {
  begin(f, id((m.flags & kFlagWarmup) ? kWarmupMeasurementOffset : kMeasurementOffset), frame_len(measurement_len_, fd_));
  f.data[0] = static_cast<uint8_t>(m.seq & 0xFF);
  int k = 1;
  for (std::size_t j = 0; j < n_meas_; ++j) {
    put(&f.data[k], m.counts[j], meas_width_[j]);
    k += meas_width_[j];
  }
  seal(f);
}

bool FrameLayout::unpack_measurement(const Frame& f, uint64_t newest_seq, Measurement& m) const noexcept {
  const FrameKind kind = classify(f.id).kind;
  if ((kind != FrameKind::kMeasurement && kind != FrameKind::kWarmupMeasurement) || f.len != frame_len(measurement_len_, fd_) || !crc_ok(f)) {
    return false;
  }
  m = Measurement{};
  m.seq = restore_seq(f.data[0], newest_seq);
  m.flags = kind == FrameKind::kWarmupMeasurement ? static_cast<uint32_t>(kFlagWarmup) : 0u;
  m.count = static_cast<uint32_t>(n_meas_);
  int k = 1;
  for (std::size_t j = 0; j < n_meas_; ++j) {
    m.counts[j] = static_cast<int32_t>(get(&f.data[k], meas_width_[j]));
    k += meas_width_[j];
  }
  return true;
}

void FrameLayout::pack_command(const Command& c, Frame& f) const noexcept {
  begin(f, id((c.seq == kNoSeq ? kWarmupAnswerOffset : kCommandOffset) + c.controller_id), frame_len(command_len_, fd_));
  f.data[0] = static_cast<uint8_t>(c.seq & 0xFF);
  f.data[1] = strength_byte(c.strength);
  int k = 2;
  for (std::size_t j = 0; j < n_cmd_; ++j) {
    // A NaN or Inf goes out as code 0 (the controller never sends one: its
    // law checks); a value beyond the code's range as its extreme, which the plant clamps.
    const double code = std::isfinite(c.values[j]) ? std::round(c.values[j] / cmd_si_per_code_[j]) : 0.0;
    const double lim = cmd_width_[j] == 2 ? 32767.0 : 2147483647.0;
    put(&f.data[k], static_cast<int64_t>(std::fmax(-lim, std::fmin(lim, code))), cmd_width_[j]);
    k += cmd_width_[j];
  }
  seal(f);
}

bool FrameLayout::unpack_command(const Frame& f, uint64_t newest_seq, Command& c) const noexcept {
  const FrameId which = classify(f.id);
  if ((which.kind != FrameKind::kCommand && which.kind != FrameKind::kWarmupAnswer) || f.len != frame_len(command_len_, fd_) ||
      !intact(f)) {
    return false;
  }
  c = Command{};
  c.seq = which.kind == FrameKind::kWarmupAnswer ? kNoSeq : restore_seq(f.data[0], newest_seq);
  c.controller_id = which.node;
  c.strength = f.data[1];
  c.count = static_cast<uint32_t>(n_cmd_);
  int k = 2;
  for (std::size_t j = 0; j < n_cmd_; ++j) {
    c.values[j] = static_cast<double>(get(&f.data[k], cmd_width_[j])) * cmd_si_per_code_[j];
    k += cmd_width_[j];
  }
  return true;
}

void FrameLayout::pack_descriptor(Frame& f) const noexcept {
  begin(f, id(kDescriptorOffset), 8);
  f.data[0] = kind_;
  f.data[1] = static_cast<uint8_t>(n_meas_);
  f.data[2] = static_cast<uint8_t>(n_cmd_);
  f.data[3] = static_cast<uint8_t>(rate_hz_ & 0xFF);
  f.data[4] = static_cast<uint8_t>(rate_hz_ >> 8);
  f.data[5] = kLayoutVersion;
  seal(f);
}

bool FrameLayout::unpack_descriptor(const Frame& f, uint32_t base_id, DescriptorInfo& out) noexcept {
  if (f.id != base_id + kDescriptorOffset || f.len != 8 || !crc_ok(f)) return false;
  out.kind = f.data[0];
  out.measurements = f.data[1];
  out.commands = f.data[2];
  out.rate_hz = static_cast<uint16_t>(f.data[3] | (f.data[4] << 8));
  out.version = f.data[5];
  return true;
}

void FrameLayout::begin(Frame& f, uint32_t id, int len) noexcept {
  f.id = id;
  f.len = static_cast<uint8_t>(len);
  f.data.fill(0);
}

bool FrameLayout::intact(const Frame& f) const noexcept {
  return crc_ok(f) || (!check_command_crc_ && classify(f.id).kind == FrameKind::kCommand);
}

void FrameLayout::seal(Frame& f) const noexcept { f.data[f.len - 1] = crc8(f.id, f.data.data(), f.len - 1); }

void FrameLayout::pack_hello(uint32_t node, Frame& f) const noexcept {
  begin(f, id(kHelloOffset + node), 1);
  seal(f);
}

void FrameLayout::pack_heartbeat(uint32_t node, ControllerRole role, uint32_t strength, Frame& f) const noexcept {
  begin(f, id(kHeartbeatOffset + node), 3);
  f.data[0] = static_cast<uint8_t>(role);
  f.data[1] = strength_byte(strength);
  seal(f);
}

bool FrameLayout::heartbeat_valid(const Frame& f) const noexcept {
  return classify(f.id).kind == FrameKind::kHeartbeat && f.len == 3 && crc_ok(f) &&
         f.data[0] <= static_cast<uint8_t>(ControllerRole::kExiting);
}

bool FrameLayout::unpack_heartbeat(const Frame& f, ControllerStatus& s) const {
  if (!heartbeat_valid(f)) return false;
  const FrameId which = classify(f.id);
  s = ControllerStatus{};
  s.name = node_name(which.node);
  s.controller_id = which.node;
  s.role = static_cast<ControllerRole>(f.data[0]);
  s.strength = f.data[1];
  return true;
}

void FrameLayout::pack_plant_status(const PlantStatusFrame& p, Frame& f) const noexcept {
  begin(f, id(kPlantStatusOffset), 4);
  f.data[0] = static_cast<uint8_t>(p.applied_node);
  f.data[1] = p.flags;
  f.data[2] = p.seq;
  seal(f);
}

bool FrameLayout::unpack_plant_status(const Frame& f, PlantStatusFrame& p) const noexcept {
  if (f.id != id(kPlantStatusOffset) || f.len != 4 || !crc_ok(f) || f.data[0] > kMaxNodes) return false;
  p.applied_node = f.data[0];
  p.flags = f.data[1];
  p.seq = f.data[2];
  return true;
}

void FrameLayout::pack_nmt(const NmtRequest& r, Frame& f) const noexcept {
  begin(f, id(kNmtOffset), 8);
  f.data[0] = static_cast<uint8_t>(r.action);
  f.data[1] = static_cast<uint8_t>(r.node);
  f.data[2] = static_cast<uint8_t>(static_cast<uint8_t>(r.previous) | (r.cold ? 0x10 : 0x00));
  for (int i = 0; i < 4; ++i) f.data[3 + i] = static_cast<uint8_t>((r.at_seq >> (8 * i)) & 0xFF);
  seal(f);
}

bool FrameLayout::unpack_nmt(const Frame& f, NmtRequest& r) const noexcept {
  if (f.id != id(kNmtOffset) || f.len != 8 || !crc_ok(f)) return false;
  // Only what hilnet control can ask on a bus: no free text, so no kSet.
  const auto action = static_cast<ControlRequest::Action>(f.data[0]);
  const uint8_t previous = f.data[2] & 0x0F;
  const bool cold = (f.data[2] & 0x10) != 0;
  if (f.data[0] > static_cast<uint8_t>(ControlRequest::Action::kExit) || f.data[1] < 1 || f.data[1] > kMaxNodes ||
      previous > static_cast<uint8_t>(ControllerRole::kExiting) || previous == static_cast<uint8_t>(ControllerRole::kActive) ||
      (f.data[2] & 0xE0) != 0 || (cold && action != ControlRequest::Action::kActivate)) {
    return false;
  }
  r.action = static_cast<ControlRequest::Action>(f.data[0]);
  r.node = f.data[1];
  r.previous = static_cast<ControllerRole>(f.data[2] & 0x0F);
  r.cold = (f.data[2] & 0x10) != 0;
  r.at_seq = 0;
  for (int i = 0; i < 4; ++i) r.at_seq |= static_cast<uint32_t>(f.data[3 + i]) << (8 * i);
  return true;
}

}  // namespace hilnet::can
