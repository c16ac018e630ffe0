// The `can:` section of a scenario: which interface, bit rates, IDs, and how
// the bus's timing is emulated (vcan has none).
#pragma once

#include <cstdint>
#include <string>

namespace hilnet::can {

enum class BusTiming { kNone, kWorstCase, kExact };

struct CanSettings {
  std::string interface = "vcan0";
  double bitrate_bps = 1e6;          // nominal (arbitration) rate
  bool fd = false;                   // CAN FD frames, data phase at data_bitrate_bps
  double data_bitrate_bps = 2e6;
  uint32_t base_id = 0x100;          // a multiple of 0x40: the plant's frames are base .. base + 0x3F
  BusTiming timing = BusTiming::kWorstCase;
};

}  // namespace hilnet::can
