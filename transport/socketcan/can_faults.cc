#include "transport/socketcan/can_faults.h"

namespace hilnet::can {

FaultDraw::FaultDraw(const CanFaults& f, uint32_t node, uint32_t stream)
    : drop_(f.drop_rate), corrupt_(f.corrupt_rate), burst_(f.burst_frames < 1 ? 1 : f.burst_frames),
      // One stream per node and socket: the nodes' faults are independent.
      rng_(f.seed * 0x9E3779B97F4A7C15ull + node * 16 + stream) {}

FrameFate FaultDraw::next() noexcept {
  if (burst_left_ > 0) {
    --burst_left_;
    return burst_fate_;
  }
  if (drop_ <= 0.0 && corrupt_ <= 0.0) return FrameFate::kDelivered;  // draws nothing
  const double u = unit_(rng_);
  burst_fate_ = u < drop_ ? FrameFate::kDropped : u < drop_ + corrupt_ ? FrameFate::kCorrupted : FrameFate::kDelivered;
  if (burst_fate_ != FrameFate::kDelivered) burst_left_ = burst_ - 1;
  return burst_fate_;
}

int FaultDraw::bit(int n_bytes) noexcept {
  if (n_bytes <= 0) return 0;
  return static_cast<int>(rng_() % static_cast<uint64_t>(8 * n_bytes));
}

}  // namespace hilnet::can
