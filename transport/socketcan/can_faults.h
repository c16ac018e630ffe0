// The bus faults one sender draws (CanFaults): for each frame it sends,
// whether the bus loses it, corrupts it, or lets it through. Seeded per node,
// so a lockstep run draws the same faults every time it sends the same
// frames. Real-time safe.
#pragma once

#include "transport/socketcan/can_settings.h"

#include <cstdint>
#include <random>

namespace hilnet::can {

enum class FrameFate { kDelivered, kDropped, kCorrupted };

class FaultDraw {
 public:
  FaultDraw(const CanFaults& f, uint32_t node, uint32_t stream);

  FrameFate next() noexcept;
  // Which bit of an n-byte frame a corruption flips.
  int bit(int n_bytes) noexcept;

 private:
  double drop_, corrupt_;
  int burst_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  FrameFate burst_fate_ = FrameFate::kDelivered;
  int burst_left_ = 0;
};

}  // namespace hilnet::can
