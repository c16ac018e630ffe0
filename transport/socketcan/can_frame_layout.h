// The frame layout of hilnet on a CAN bus (idl/hilnet_can.dbc decodes it).
// Every message is one frame, classical (8 bytes) or CAN FD (up to 64):
//
//   ID base + 0x10  measurement    [seq][channel values][crc]
//   ID base + 0x11  warm-up measurement (not a sample), same layout
//   ID base + 0x20  command        [seq][controller id][channel values][crc]
//   ID base + 0x21  answer to warm-up, same layout
//   ID base + 0x01  descriptor     [plant kind][measurements][commands][rate_hz u16 LE][layout version][crc]
//   ID base + 0x02  controller hello (empty but for [crc]): a controller is listening
//
// Commands sit above measurements in priority (lower ID wins arbitration).
// seq is the sample number mod 256; the receiver restores the full number
// from the newest it knows. Channel values are converter codes, little
// endian, 16-bit where the channel's range fits, else 32-bit: measurements
// in A/D counts, commands in D/A codes (value / si_per_count), so nothing is
// lost that the plant's converters keep. crc is CRC-8/SAE-J1850 (poly 0x1D,
// init 0xFF, xor-out 0xFF) over the 11-bit ID (two bytes, little endian) and
// the payload before it. Not-real-time parts are marked; the rest is
// real-time safe.
#pragma once

#include "transport/domain_types.h"

#include <array>
#include <cstdint>
#include <string>

namespace hilnet::can {

constexpr uint32_t kDescriptorOffset = 0x01, kHelloOffset = 0x02;
constexpr uint32_t kMeasurementOffset = 0x10, kWarmupMeasurementOffset = 0x11;
constexpr uint32_t kCommandOffset = 0x20, kWarmupCommandOffset = 0x21;
constexpr uint8_t kLayoutVersion = 1;

struct Frame {
  uint32_t id = 0;
  uint8_t len = 0;
  std::array<uint8_t, 64> data{};
};

uint8_t crc8(uint32_t id, const uint8_t* data, int n) noexcept;
uint8_t plant_kind_code(const std::string& kind) noexcept;  // 1 bearing, 2 stepper, 3 stage, 0 other
std::string plant_kind_name(uint8_t code);

class FrameLayout {
 public:
  // Not real-time safe: throws std::invalid_argument when a message does not
  // fit one frame (naming it, and suggesting can.fd), or base_id leaves the 11-bit range.
  FrameLayout(const PlantDescriptor& d, uint32_t base_id, bool fd);

  uint32_t id(uint32_t offset) const noexcept { return base_id_ + offset; }
  int measurement_bytes() const noexcept { return measurement_len_; }
  int command_bytes() const noexcept { return command_len_; }

  void pack_measurement(const Measurement& m, Frame& f) const noexcept;
  // False when the CRC or the length is wrong. `newest_seq` restores the full sequence number.
  bool unpack_measurement(const Frame& f, uint64_t newest_seq, Measurement& m) const noexcept;
  void pack_command(const Command& c, Frame& f) const noexcept;
  bool unpack_command(const Frame& f, uint64_t newest_seq, Command& c) const noexcept;
  void pack_descriptor(Frame& f) const noexcept;
  // What a descriptor frame says, or false when it is corrupt.
  struct DescriptorInfo {
    uint8_t kind = 0, measurements = 0, commands = 0, version = 0;
    uint16_t rate_hz = 0;
  };
  static bool unpack_descriptor(const Frame& f, uint32_t base_id, DescriptorInfo& out) noexcept;
  void pack_hello(Frame& f) const noexcept;

 private:
  uint32_t base_id_;
  bool fd_;
  uint8_t kind_;
  uint16_t rate_hz_;
  std::size_t n_meas_, n_cmd_;
  std::array<uint8_t, kMaxChannels> meas_width_{}, cmd_width_{};  // 2 or 4 bytes
  std::array<double, kMaxChannels> cmd_si_per_code_{};
  int measurement_len_ = 0, command_len_ = 0;
};

// The value of one code on the wire: the channel's converter quantum, or for
// a channel the plant takes unquantised (si_per_count 0: the stepper's
// forces) its range over 16 bits. Codes are 16-bit where the range fits.
double wire_quantum(const ChannelDescriptor& c) noexcept;
int wire_bytes(const ChannelDescriptor& c) noexcept;

// The full sequence number whose low byte is `low` nearest to `newest` (the
// newest known, or one past it).
uint64_t restore_seq(uint8_t low, uint64_t newest) noexcept;

}  // namespace hilnet::can
