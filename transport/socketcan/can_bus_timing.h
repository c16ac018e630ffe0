// How long a CAN frame occupies the bus, and a bus that serialises and
// arbitrates frames, since vcan passes them instantly. Frame lengths follow
// Davis, Burns, Bril & Lukkien (2007) for the worst case of bit stuffing, or
// count the stuff bits of the actual frame (the two models can-utils'
// canbusload offers: default and -e). All functions are real-time safe.
#pragma once

#include <cstdint>

namespace hilnet::can {

enum class StuffingModel { kWorstCase, kExact };

// Classical CAN: bits on the bus including the 3-bit interframe space.
// Worst case (Davis et al. 2007, eq. 1): g + 8n + 13 + floor((g + 8n - 1) / 4)
// with g = 34 (11-bit ID) or 54 (29-bit ID).
int classic_frame_bits_worst_case(int data_bytes, bool extended_id) noexcept;
// The same frame with the stuff bits it really has (SOF to CRC), its CRC-15 computed.
int classic_frame_bits_exact(uint32_t id, bool extended_id, const uint8_t* data, int data_bytes) noexcept;

// CAN FD (ISO 11898-1:2015, 11-bit ID, BRS): the arbitration phase at the
// nominal rate, the data phase (from BRS to the CRC delimiter) at the data
// rate. Worst-case dynamic stuffing in the arbitration and control fields,
// fixed stuff bits in the CRC field. Seconds on the bus.
double fd_frame_time_s(int data_bytes, double nominal_bps, double data_bps) noexcept;
// The CAN FD payload size (0-8, 12, 16, 20, 24, 32, 48, 64) that holds n bytes.
int fd_padded_length(int n) noexcept;

// A shared bus as one receiver models it: frames are queued when the kernel
// saw them (on vcan: when they were sent); whenever the bus falls idle, the
// lowest ID among the frames then waiting wins arbitration and occupies the
// bus for its duration. Nobody sees a frame before its last bit has passed.
// The receiver offers every frame it reads and asks, as time goes by, which
// have been delivered. Fixed capacity; real-time safe.
class BusModel {
 public:
  static constexpr int kCapacity = 64;
  // A slot per frame the model holds: kCapacity waiting and one on the bus.
  static constexpr int kSlots = kCapacity + 1;
  // The slot the frame is held in (the receiver keeps its data there until
  // it is delivered), or -1: the frame is dropped. When kCapacity frames are
  // already waiting, the frame of the highest ID among them gives way to a
  // frame of a lower one (a real node's own queue holds it, and it would
  // lose arbitration anyway), so a node flooding at a low priority costs
  // the others its bus time and no more; otherwise the new frame is dropped.
  int offer(int64_t queued_ns, uint32_t id, int64_t duration_ns) noexcept;
  // The next frame whose last bit has passed by now_ns: its slot and delivery time.
  bool pop_delivered(int64_t now_ns, int& slot, int64_t& delivered_ns) noexcept;
  // When something next happens (a delivery or an arbitration), or INT64_MAX.
  int64_t next_event_ns() const noexcept;
  // The earliest a frame `wanted` picks can be delivered (exact for the
  // frame on the bus, a lower bound for one still waiting), or INT64_MAX:
  // a receiver need not wake for the others.
  template <typename Wanted>
  int64_t next_wanted_delivery_ns(Wanted wanted) const noexcept {
    if (busy_ && wanted(on_bus_.id)) return on_bus_.end_ns;
    const int64_t free = busy_ ? on_bus_.end_ns : free_at_ns_;
    int64_t best = INT64_MAX;
    for (int i = 0; i < waiting_count_; ++i) {
      if (!wanted(waiting_[i].id)) continue;
      const int64_t start = waiting_[i].queued_ns > free ? waiting_[i].queued_ns : free;
      if (start + waiting_[i].duration_ns < best) best = start + waiting_[i].duration_ns;
    }
    return best;
  }

  int64_t busy_ns() const noexcept { return busy_ns_; }
  int64_t first_ns() const noexcept { return first_ns_; }
  int64_t last_ns() const noexcept { return free_at_ns_; }
  uint64_t frames() const noexcept { return frames_; }
  uint64_t dropped() const noexcept { return dropped_; }  // refused, or given way to a lower ID
  int64_t max_wait_ns() const noexcept { return max_wait_ns_; }  // longest queued-to-start
  // What senders asked of the bus, refused frames included, and over what span:
  // above 1 the bus is overloaded and its queue grows without bound.
  int64_t offered_ns() const noexcept { return offered_ns_; }
  int64_t last_queued_ns() const noexcept { return last_queued_ns_; }

 private:
  struct Frame {
    int64_t queued_ns = 0, duration_ns = 0, end_ns = 0;
    uint32_t id = 0;
    int slot = 0;
  };
  Frame waiting_[kCapacity];
  int waiting_count_ = 0;
  bool slot_taken_[kSlots] = {};
  Frame on_bus_;
  bool busy_ = false;
  int64_t free_at_ns_ = 0;
  int64_t busy_ns_ = 0, first_ns_ = -1, max_wait_ns_ = 0, offered_ns_ = 0, last_queued_ns_ = 0;
  uint64_t frames_ = 0, dropped_ = 0;
};

}  // namespace hilnet::can
