// Whole-run loop latency and deadline misses, kept in fixed memory: a run too
// long to log sample by sample (a soak) still reports them over every sample.
#pragma once

#include "common/percentile.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace hilnet {

class LatencyTally {
 public:
  static constexpr int64_t kBinNs = 1000;      // 1 us bins
  static constexpr std::size_t kBins = 100000;  // to 100 ms; beyond goes to the last bin (max is exact)

  // Not real-time safe: allocates the histogram.
  LatencyTally() : bins_(kBins, 0) {}

  // A deadline miss: the sample's command was not applied by the next sample
  // (latency_ns < 0 means never answered).
  static bool missed(int64_t latency_ns, int64_t period_ns) noexcept { return latency_ns < 0 || latency_ns > period_ns; }

  // One sample's outcome.
  void add(int64_t latency_ns, int64_t period_ns) noexcept {
    ++samples_;
    if (missed(latency_ns, period_ns)) ++misses_;
    if (latency_ns < 0) return;
    ++answered_;
    sum_ns_ += static_cast<double>(latency_ns);
    max_ns_ = std::max(max_ns_, latency_ns);
    ++bins_[std::min<std::size_t>(kBins - 1, static_cast<std::size_t>(latency_ns / kBinNs))];
  }
  void merge(const LatencyTally& o) noexcept {
    samples_ += o.samples_;
    misses_ += o.misses_;
    answered_ += o.answered_;
    sum_ns_ += o.sum_ns_;
    max_ns_ = std::max(max_ns_, o.max_ns_);
    for (std::size_t i = 0; i < kBins; ++i) bins_[i] += o.bins_[i];
  }

  uint64_t samples() const noexcept { return samples_; }
  uint64_t misses() const noexcept { return misses_; }
  uint64_t answered() const noexcept { return answered_; }
  double mean_us() const noexcept { return answered_ ? sum_ns_ / static_cast<double>(answered_) * 1e-3 : 0.0; }
  double max_us() const noexcept { return static_cast<double>(max_ns_) * 1e-3; }
  // The q-percentile (common/percentile.h) of the binned latencies, as the
  // upper edge of its 1 us bin (the max if that is lower).
  double quantile_us(double q) const noexcept {
    if (answered_ == 0) return 0.0;
    const uint64_t rank = nearest_rank_index(q, answered_) + 1;  // the same rule as every exact percentile
    uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins_[i];
      if (seen >= rank) return std::min(static_cast<double>((i + 1) * kBinNs) * 1e-3, max_us());
    }
    return max_us();
  }

 private:
  std::vector<uint32_t> bins_;
  uint64_t samples_ = 0, misses_ = 0, answered_ = 0;
  double sum_ns_ = 0.0;
  int64_t max_ns_ = 0;
};

}  // namespace hilnet
