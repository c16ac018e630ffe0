// The one percentile rule everything that reports one uses: nearest rank.
// The q-percentile of n values is the smallest value with at least q n values
// at or below it (rank ceil(q n), 1-based); q = 1 is the maximum. A value of
// the data, never interpolated, so a p99 is a latency that happened.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace hilnet {

// The 0-based index of the q-percentile in n sorted values (n > 0).
inline std::size_t nearest_rank_index(double q, std::size_t n) noexcept {
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(n) - 1e-9);
  return std::min(n - 1, static_cast<std::size_t>(std::max(1.0, rank)) - 1);
}

// The q-percentile of values (NaNs ignored); 0 when there are none.
template <class T>
T percentile(std::vector<T> values, double q) {
  if constexpr (std::is_floating_point_v<T>) {
    values.erase(std::remove_if(values.begin(), values.end(), [](T x) { return std::isnan(x); }), values.end());
  }
  if (values.empty()) return T{};
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(nearest_rank_index(q, values.size()));
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

}  // namespace hilnet
