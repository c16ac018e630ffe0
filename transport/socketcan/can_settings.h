// The `can:` section of a scenario: which interface, bit rates, IDs, how the
// bus's timing is emulated (vcan has none), and the faults it injects.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hilnet::can {

enum class BusTiming { kNone, kWorstCase, kExact };

// A stretch of one node's time: [at_s, at_s + duration_s) of the plant's
// sample clock, entered at the first sample at or after at_s the node sees.
// Node 0 is the plant, 1..kMaxNodes the controllers (their ids).
struct NodeWindow {
  uint32_t node = 0;
  double at_s = 0.0, duration_s = 0.0;
};

// Faults of the bus, seeded, drawn by each sender frame by frame: a fault
// event loses or corrupts `burst_frames` frames in a row. A corrupted frame
// has one bit flipped after its CRC was computed (a fault the CAN
// controller's own CRC missed, or a bad gateway): the receivers' CRC-8 must
// reject it.
struct CanFaults {
  double drop_rate = 0.0;     // fault events per frame that lose frames
  double corrupt_rate = 0.0;  // fault events per frame that corrupt frames
  int burst_frames = 1;
  uint64_t seed = 1;
  // The node leaves the bus (the CAN controller's bus-off state, then its
  // recovery): it sends nothing and hears nothing.
  std::vector<NodeWindow> bus_off;
  // A controller's agent sends no heartbeat while its loop still commands
  // (an agent stuck in its heartbeat): what the plant's heartbeat consumer is for.
  std::vector<NodeWindow> heartbeat_loss;

  bool any() const { return drop_rate > 0.0 || corrupt_rate > 0.0 || !bus_off.empty() || !heartbeat_loss.empty(); }
};

struct CanSettings {
  std::string interface = "vcan0";
  double bitrate_bps = 1e6;          // nominal (arbitration) rate
  bool fd = false;                   // CAN FD frames, data phase at data_bitrate_bps
  double data_bitrate_bps = 2e6;
  uint32_t base_id = 0x100;          // a multiple of 0x40: the plant's frames are base .. base + 0x3F
  BusTiming timing = BusTiming::kWorstCase;
  // The plant's heartbeat consumer (CANopen's consumer time, object 0x1016):
  // from a node's first heartbeat on, a node silent this long counts as
  // failed and its commands are not applied until it beats again, so the
  // standby takes over after failover_after_samples as when commands stop.
  // The agents beat every 0.2 s; heartbeats lost to drop or corruption faults,
  // or to a bus-off longer than the timeout less one beat, count as silence,
  // as on a real bus. 0: no consumer (always in lockstep).
  double heartbeat_timeout_s = 0.5;
  // false: the plant takes command frames whatever their CRC, only to show
  // what the check catches (FrameLayout::set_check_command_crc).
  bool check_command_crc = true;
  CanFaults faults;
};

}  // namespace hilnet::can
