// Link emulation: added delay, jitter and loss on one path of the loop (plant ->
// controller measurements, or controller -> plant commands), drawn from a seeded
// generator so that a latency study is reproducible. It adds to whatever the
// real transport takes; in lockstep it is the whole link.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace hilnet {

struct LinkPathSettings {
  enum class Jitter { kUniform, kNormal, kEmpirical };
  double delay_s = 0.0;     // constant added delay
  double jitter_s = 0.0;    // uniform: half-width of U(-j, +j); normal: standard deviation
  Jitter jitter = Jitter::kUniform;
  // kEmpirical: each packet's added delay is delay_s plus one of these, drawn
  // uniformly (a previous run's loop latencies).
  std::vector<double> empirical_s;
  double loss = 0.0;        // probability that a packet is lost

  bool active() const noexcept {
    return delay_s > 0.0 || jitter_s > 0.0 || loss > 0.0 || jitter == Jitter::kEmpirical;
  }
  // The mean added delay (ignoring the clamp at zero), for the phase budget.
  double mean_delay_s() const noexcept {
    if (jitter != Jitter::kEmpirical || empirical_s.empty()) return delay_s;
    double sum = 0.0;
    for (double d : empirical_s) sum += d;
    return delay_s + sum / static_cast<double>(empirical_s.size());
  }
};

struct LinkSettings {
  LinkPathSettings measurement;  // plant -> controller
  LinkPathSettings command;      // controller -> plant
  uint64_t seed = 1;
  bool active() const noexcept { return measurement.active() || command.active(); }
};

// One path. Real-time safe once constructed (the generator and the
// distributions keep no heap state; the empirical table is read only).
class LinkPath {
 public:
  LinkPath(const LinkPathSettings& s, uint64_t seed) : s_(s), rng_(seed) {}

  bool active() const noexcept { return s_.active(); }
  // Whether the next packet is lost; draws only when loss is configured, so a
  // lossless link gives the same delays for every seed.
  bool lose() noexcept { return s_.loss > 0.0 && unit_(rng_) < s_.loss; }
  // The next packet's added delay, never negative.
  double delay_s() noexcept {
    double d = s_.delay_s;
    switch (s_.jitter) {
      case LinkPathSettings::Jitter::kUniform:
        if (s_.jitter_s > 0.0) d += s_.jitter_s * (2.0 * unit_(rng_) - 1.0);
        break;
      case LinkPathSettings::Jitter::kNormal:
        if (s_.jitter_s > 0.0) d += s_.jitter_s * normal_(rng_);
        break;
      case LinkPathSettings::Jitter::kEmpirical:
        if (!s_.empirical_s.empty()) {
          const auto i = static_cast<std::size_t>(unit_(rng_) * static_cast<double>(s_.empirical_s.size()));
          d += s_.empirical_s[i < s_.empirical_s.size() ? i : s_.empirical_s.size() - 1];
        }
        break;
    }
    return d > 0.0 ? d : 0.0;
  }

 private:
  const LinkPathSettings& s_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// Packets held back by the emulated link until their due time (ns on any
// clock), kept in due order: with jitter a later packet can overtake an
// earlier one, as on a real network. Fixed capacity; real-time safe.
template <typename Packet, std::size_t Capacity = 256>
class DelayLine {
 public:
  // False when full (the packet is then lost).
  bool push(int64_t due_ns, const Packet& p) noexcept {
    if (size_ == Capacity) return false;
    std::size_t i = size_++;
    while (i > 0 && slot(i - 1).due_ns > due_ns) {
      slot(i) = slot(i - 1);
      --i;
    }
    slot(i) = {due_ns, p};
    return true;
  }
  bool due(int64_t now_ns) const noexcept { return size_ > 0 && slot(0).due_ns <= now_ns; }
  int64_t next_due_ns() const noexcept { return size_ > 0 ? slot(0).due_ns : std::numeric_limits<int64_t>::max(); }
  // The earliest packet; valid until the next push.
  const Packet& pop() noexcept {
    const Packet& p = slot(0).packet;
    head_ = (head_ + 1) % Capacity;
    --size_;
    return p;
  }
  std::size_t size() const noexcept { return size_; }

 private:
  struct Entry {
    int64_t due_ns = 0;
    Packet packet{};
  };
  Entry& slot(std::size_t i) noexcept { return entries_[(head_ + i) % Capacity]; }
  const Entry& slot(std::size_t i) const noexcept { return entries_[(head_ + i) % Capacity]; }
  std::array<Entry, Capacity> entries_{};
  std::size_t head_ = 0, size_ = 0;
};

}  // namespace hilnet
