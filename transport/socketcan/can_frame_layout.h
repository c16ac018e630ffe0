// The frame layout of hilnet on a CAN bus (idl/hilnet_can.dbc decodes it).
// Every message is one frame, classical (8 bytes) or CAN FD (up to 64). One
// plant and up to kMaxNodes controller nodes (node n is the controller with
// id n) share the plant's 64 IDs, base .. base + 0x3F:
//
//   base + 0x00      management (NMT-like)  [action][node][previous | cold << 4][at_seq u32 LE][crc]
//   base + 0x01      descriptor      [plant kind][measurements][commands][rate_hz u16 LE][layout version][0][crc]
//   base + 0x03      plant status    [applied node][flags][seq][crc]: whose commands the plant applies,
//                                    sent when that changes and every heartbeat period
//   base + 0x10      measurement     [seq][channel values][crc]
//   base + 0x11      warm-up measurement (not a sample), same layout
//   base + 0x20 + n  command of node n        [seq][strength][channel values][crc]
//   base + 0x28 + n  warm-up answer of node n, same layout
//   base + 0x30 + n  heartbeat of node n      [role][strength][crc] (CANopen's 0x700 + node)
//   base + 0x38 + n  hello of node n          [crc]: node n is listening
//
// Management frames outrank everything, as CANopen's NMT does; commands sit
// above the nodes' heartbeats, lower nodes above higher ones (a lower ID wins
// arbitration). Each node has IDs of its own: two nodes sending one ID with
// different data at once would be a bit error on a real bus.
// seq is the sample number mod 256; the receiver restores the full number
// from the newest it knows. Channel values are converter codes, little
// endian, 16-bit where the channel's range fits, else 32-bit: measurements
// in A/D counts, commands in D/A codes (value / si_per_count), so nothing is
// lost that the plant's converters keep. strength is the ownership strength,
// saturated at 255. crc is CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, xor-out
// 0xFF) over the 11-bit ID (two bytes, little endian) and the payload before
// it. Not-real-time parts are marked; the rest is real-time safe.
#pragma once

#include "transport/domain_types.h"

#include <array>
#include <cstdint>
#include <string>

namespace hilnet::can {

constexpr uint32_t kNmtOffset = 0x00, kDescriptorOffset = 0x01, kPlantStatusOffset = 0x03;
constexpr uint32_t kMeasurementOffset = 0x10, kWarmupMeasurementOffset = 0x11;
constexpr uint32_t kCommandOffset = 0x20, kWarmupAnswerOffset = 0x28, kHeartbeatOffset = 0x30, kHelloOffset = 0x38;
constexpr uint32_t kMaxNodes = 7;  // controller ids 1..7
constexpr uint8_t kLayoutVersion = 2;

struct Frame {
  uint32_t id = 0;
  uint8_t len = 0;
  std::array<uint8_t, 64> data{};
};

enum class FrameKind { kNmt, kDescriptor, kPlantStatus, kMeasurement, kWarmupMeasurement, kCommand, kWarmupAnswer, kHeartbeat, kHello, kOther };

// What an ID of the plant's range is, and whose (node 0: the plant's own or a management frame).
struct FrameId {
  FrameKind kind = FrameKind::kOther;
  uint32_t node = 0;
};
FrameId classify(uint32_t id, uint32_t base_id) noexcept;

// CRC-8/SAE-J1850 of n bytes (check value 0x4B for "123456789").
uint8_t crc8_sae_j1850(const uint8_t* data, int n, uint8_t init = 0xFF) noexcept;
// hilnet's frame CRC: the same over the ID's two bytes (little endian), then the payload.
uint8_t crc8(uint32_t id, const uint8_t* data, int n) noexcept;
bool crc_ok(const Frame& f) noexcept;
uint8_t plant_kind_code(const std::string& kind) noexcept;  // 1 bearing, 2 stepper, 3 stage, 0 other
std::string plant_kind_name(uint8_t code);

// A management request on the bus: ControlRequest without names (a node id)
// or free text (activate's one argument is a flag).
struct NmtRequest {
  ControlRequest::Action action = ControlRequest::Action::kActivate;
  uint32_t node = 0;
  ControllerRole previous = ControllerRole::kStandby;
  bool cold = false;
  uint32_t at_seq = 0;
};

// What a plant status frame says.
struct PlantStatusFrame {
  uint32_t applied_node = 0;  // 0: no command applied yet
  uint8_t flags = 0;          // kFlagSafeState, kFlagContact (low byte)
  uint8_t seq = 0;
};

class FrameLayout {
 public:
  // Not real-time safe: throws std::invalid_argument when a message does not
  // fit one frame (naming it, and suggesting can.fd), or base_id leaves the 11-bit range.
  FrameLayout(const PlantDescriptor& d, uint32_t base_id, bool fd);

  // can.check_command_crc: false takes a command frame whatever its CRC, to
  // show what the check catches (tests/integration/can_vm_test.cc). Never
  // in a deployment: a corrupted command then reaches the coils.
  void set_check_command_crc(bool check) noexcept { check_command_crc_ = check; }
  // The frame's CRC holds, or it is a command and command CRCs go unchecked.
  bool intact(const Frame& f) const noexcept;

  uint32_t base_id() const noexcept { return base_id_; }
  uint32_t id(uint32_t offset) const noexcept { return base_id_ + offset; }
  int measurement_bytes() const noexcept { return measurement_len_; }
  int command_bytes() const noexcept { return command_len_; }
  FrameId classify(uint32_t id) const noexcept { return can::classify(id, base_id_); }

  void pack_measurement(const Measurement& m, Frame& f) const noexcept;
  // False when the CRC or the length is wrong. `newest_seq` restores the full sequence number.
  bool unpack_measurement(const Frame& f, uint64_t newest_seq, Measurement& m) const noexcept;
  // The command's node is its controller_id (1..kMaxNodes); a warm-up answer has seq kNoSeq.
  void pack_command(const Command& c, Frame& f) const noexcept;
  bool unpack_command(const Frame& f, uint64_t newest_seq, Command& c) const noexcept;
  void pack_descriptor(Frame& f) const noexcept;
  // What a descriptor frame says, or false when it is corrupt.
  struct DescriptorInfo {
    uint8_t kind = 0, measurements = 0, commands = 0, version = 0;
    uint16_t rate_hz = 0;
  };
  static bool unpack_descriptor(const Frame& f, uint32_t base_id, DescriptorInfo& out) noexcept;
  void pack_hello(uint32_t node, Frame& f) const noexcept;
  void pack_heartbeat(uint32_t node, ControllerRole role, uint32_t strength, Frame& f) const noexcept;
  bool heartbeat_valid(const Frame& f) const noexcept;
  bool unpack_heartbeat(const Frame& f, ControllerStatus& s) const;  // not real-time safe (names the node)
  void pack_plant_status(const PlantStatusFrame& p, Frame& f) const noexcept;
  bool unpack_plant_status(const Frame& f, PlantStatusFrame& p) const noexcept;
  void pack_nmt(const NmtRequest& r, Frame& f) const noexcept;
  bool unpack_nmt(const Frame& f, NmtRequest& r) const noexcept;

 private:
  static void begin(Frame& f, uint32_t id, int len) noexcept;  // an empty frame of that ID and length
  void seal(Frame& f) const noexcept;                          // the CRC into the last byte

  uint32_t base_id_;
  bool fd_;
  uint8_t kind_;
  uint16_t rate_hz_;
  std::size_t n_meas_, n_cmd_;
  std::array<uint8_t, kMaxChannels> meas_width_{}, cmd_width_{};  // 2 or 4 bytes
  std::array<double, kMaxChannels> cmd_si_per_code_{};
  int measurement_len_ = 0, command_len_ = 0;
  bool check_command_crc_ = true;
};

// The name a node's heartbeat gives the controller it came from (the bus carries no names).
std::string node_name(uint32_t node);

// The value of one code on the wire: the channel's converter quantum, or for
// a channel the plant takes unquantised (si_per_count 0: the stepper's
// forces) its range over 16 bits. Codes are 16-bit where the range fits.
double wire_quantum(const ChannelDescriptor& c) noexcept;
int wire_bytes(const ChannelDescriptor& c) noexcept;

// The full sequence number whose low byte is `low` nearest to `newest` (the
// newest known, or one past it).
uint64_t restore_seq(uint8_t low, uint64_t newest) noexcept;

}  // namespace hilnet::can
