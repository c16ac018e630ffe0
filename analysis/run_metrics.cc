#include "analysis/run_metrics.h"

#include "common/percentile.h"

#include <algorithm>
#include <cmath>

namespace hilnet {

StepMetrics step_metrics(std::span<const double> t, std::span<const double> y, const ReferenceSettings& r,
                         double band_fraction) {
  StepMetrics m;
  if (r.kind != ReferenceSettings::Kind::kStep || t.empty()) return m;
  const double step = r.final_m - r.initial_m;
  if (step == 0.0) return m;
  const double dir = step > 0 ? 1.0 : -1.0;
  std::size_t first = 0;
  while (first < t.size() && t[first] < r.step_time_s) ++first;
  if (first + 2 >= t.size()) return m;
  double peak = -INFINITY;
  std::optional<double> t10, t90;
  std::optional<std::size_t> last_out;
  const double band = band_fraction * std::fabs(step);
  for (std::size_t i = first; i < t.size(); ++i) {
    if (std::isnan(y[i])) continue;
    const double progress = (y[i] - r.initial_m) / step;
    peak = std::max(peak, dir * (y[i] - r.final_m));
    if (!t10 && progress >= 0.1) t10 = t[i];
    if (!t90 && progress >= 0.9) t90 = t[i];
    if (std::fabs(y[i] - r.final_m) > band) last_out = i;
  }
  m.overshoot_pct = std::max(0.0, peak) / std::fabs(step) * 100.0;
  if (t10 && t90) m.rise_time_s = *t90 - *t10;
  if (!last_out) {
    m.settling_time_s = 0.0;
  } else if (*last_out + 1 < t.size()) {
    m.settling_time_s = t[*last_out + 1] - r.step_time_s;
  }
  // Steady state: the mean error over the last 10 % of the post-step window.
  const std::size_t tail = std::max<std::size_t>(1, (t.size() - first) / 10);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = t.size() - tail; i < t.size(); ++i) {
    if (!std::isnan(y[i])) {
      sum += y[i] - r.final_m;
      ++n;
    }
  }
  if (n > 0) m.steady_state_error_m = sum / static_cast<double>(n);
  return m;
}

Percentiles percentiles(std::span<const double> values) {
  std::vector<double> v;
  v.reserve(values.size());
  std::copy_if(values.begin(), values.end(), std::back_inserter(v), [](double x) { return !std::isnan(x); });
  Percentiles p;
  p.count = v.size();
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[nearest_rank_index(q, v.size())]; };
  p.p50 = at(0.5);
  p.p90 = at(0.9);
  p.p99 = at(0.99);
  p.p999 = at(0.999);
  p.max = v.back();
  return p;
}

}  // namespace hilnet
