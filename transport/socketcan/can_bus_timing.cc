#include "transport/socketcan/can_bus_timing.h"

#include <algorithm>
#include <cstdint>

namespace hilnet::can {

int classic_frame_bits_worst_case(int n, bool extended_id) noexcept {
  const int g = extended_id ? 54 : 34;
  return g + 8 * n + 13 + (g + 8 * n - 1) / 4;
}

namespace {

// The bits of a classical data frame from SOF to the end of the CRC, the
// region bit stuffing applies to. Returns how many were written.
int frame_bits(uint32_t id, bool extended_id, const uint8_t* data, int n, uint8_t* bits) noexcept {
  int k = 0;
  auto put = [&](uint32_t value, int width) {
    for (int i = width - 1; i >= 0; --i) bits[k++] = static_cast<uint8_t>((value >> i) & 1u);
  };
  put(0, 1);  // SOF, dominant
  if (!extended_id) {
    put(id & 0x7FF, 11);
    put(0, 1);  // RTR: data frame
    put(0, 1);  // IDE
    put(0, 1);  // r0
  } else {
    put((id >> 18) & 0x7FF, 11);
    put(1, 1);  // SRR
    put(1, 1);  // IDE
    put(id & 0x3FFFF, 18);
    put(0, 1);  // RTR
    put(0, 2);  // r1, r0
  }
  put(static_cast<uint32_t>(n), 4);
  for (int i = 0; i < n; ++i) put(data[i], 8);
  // CRC-15/CAN over everything so far.
  uint32_t crc = 0;
  for (int i = 0; i < k; ++i) {
    const uint32_t next = ((crc >> 14) & 1u) ^ bits[i];
    crc = (crc << 1) & 0x7FFF;
    if (next) crc ^= 0x4599;
  }
  put(crc, 15);
  return k;
}

}  // namespace

int classic_frame_bits_exact(uint32_t id, bool extended_id, const uint8_t* data, int n) noexcept {
  uint8_t bits[160];
  const int k = frame_bits(id, extended_id, data, std::clamp(n, 0, 8), bits);
  // After five equal bits the sender inserts one of the other value; stuff
  // bits count towards the next run.
  int stuffed = 0, run = 1;
  uint8_t last = bits[0];
  for (int i = 1; i < k; ++i) {
    if (bits[i] == last) {
      if (++run == 5) {
        ++stuffed;
        last = static_cast<uint8_t>(!last);
        run = 1;
      }
    } else {
      last = bits[i];
      run = 1;
    }
  }
  return k + stuffed + 13;  // CRC delimiter, ACK slot and delimiter, EOF (7), interframe space (3)
}

int fd_padded_length(int n) noexcept {
  static const int sizes[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (int s : sizes) {
    if (n <= s) return s;
  }
  return 64;
}

double fd_frame_time_s(int data_bytes, double nominal_bps, double data_bps) noexcept {
  const int n = fd_padded_length(data_bytes);
  // Arbitration phase, nominal rate: SOF, 11-bit ID, RRS, IDE, FDF, res, BRS
  // (17 bits, worst-case stuffing one in four after the first), then after
  // the CRC delimiter: ACK slot and delimiter, EOF (7), interframe space (3).
  const double arbitration_bits = 17 + (17 - 1) / 4 + 1 + 1 + 7 + 3;
  // Data phase, data rate: ESI, DLC (5 bits), the data (worst-case dynamic
  // stuffing), the stuff count (4) and CRC (17 or 21) with a fixed stuff bit
  // every four bits, and the CRC delimiter.
  const int crc = n <= 16 ? 17 : 21;
  const int dynamic = 5 + 8 * n;
  const double data_bits = dynamic + (dynamic - 1) / 4 + (4 + crc) + (4 + crc + 3) / 4 + 1;
  return arbitration_bits / nominal_bps + data_bits / data_bps;
}

int BusModel::offer(int64_t queued_ns, uint32_t id, int64_t duration_ns) noexcept {
  if (first_ns_ < 0) first_ns_ = queued_ns;
  offered_ns_ += duration_ns;
  last_queued_ns_ = std::max(last_queued_ns_, queued_ns);
  if (waiting_count_ == kCapacity) {
    int lowest_priority = 0;
    for (int i = 1; i < kCapacity; ++i) {
      if (waiting_[i].id > waiting_[lowest_priority].id ||
          (waiting_[i].id == waiting_[lowest_priority].id && waiting_[i].queued_ns > waiting_[lowest_priority].queued_ns)) {
        lowest_priority = i;
      }
    }
    ++dropped_;
    if (id >= waiting_[lowest_priority].id) return -1;
    const int slot = waiting_[lowest_priority].slot;
    waiting_[lowest_priority] = {queued_ns, duration_ns, 0, id, slot};
    return slot;
  }
  int slot = 0;
  while (slot_taken_[slot]) ++slot;  // at most kCapacity waiting and one on the bus: one of kSlots is free
  slot_taken_[slot] = true;
  waiting_[waiting_count_++] = {queued_ns, duration_ns, 0, id, slot};
  return slot;
}

int64_t BusModel::next_event_ns() const noexcept {
  if (busy_) return on_bus_.end_ns;
  if (waiting_count_ == 0) return INT64_MAX;
  int64_t earliest = INT64_MAX;
  for (int i = 0; i < waiting_count_; ++i) earliest = std::min(earliest, waiting_[i].queued_ns);
  return std::max(free_at_ns_, earliest);
}

bool BusModel::pop_delivered(int64_t now_ns, int& slot, int64_t& delivered_ns) noexcept {
  while (true) {
    if (busy_) {
      if (on_bus_.end_ns > now_ns) return false;
      busy_ = false;
      free_at_ns_ = on_bus_.end_ns;
      slot = on_bus_.slot;
      slot_taken_[slot] = false;  // the receiver copies the frame out before it offers another
      delivered_ns = on_bus_.end_ns;
      return true;
    }
    if (waiting_count_ == 0) return false;
    const int64_t decide = next_event_ns();
    if (decide > now_ns) return false;
    // Arbitration among the frames waiting when the bus fell idle.
    int winner = -1;
    for (int i = 0; i < waiting_count_; ++i) {
      if (waiting_[i].queued_ns > decide) continue;
      if (winner < 0 || waiting_[i].id < waiting_[winner].id ||
          (waiting_[i].id == waiting_[winner].id && waiting_[i].queued_ns < waiting_[winner].queued_ns)) {
        winner = i;
      }
    }
    on_bus_ = waiting_[winner];
    waiting_[winner] = waiting_[--waiting_count_];
    on_bus_.end_ns = decide + on_bus_.duration_ns;
    max_wait_ns_ = std::max(max_wait_ns_, decide - on_bus_.queued_ns);
    busy_ns_ += on_bus_.duration_ns;
    ++frames_;
    busy_ = true;
  }
}

}  // namespace hilnet::can
