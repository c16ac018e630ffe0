// The figures of merit of a run's samples: step metrics, and latency
// percentiles by the one rule of common/percentile.h. Not real-time safe.
#pragma once

#include "common/reference.h"

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace hilnet {

struct StepMetrics {
  std::optional<double> overshoot_pct;
  std::optional<double> rise_time_s;       // 10 % to 90 % of the step
  std::optional<double> settling_time_s;   // into the 2 % band and staying there
  std::optional<double> steady_state_error_m;
};

// Step metrics of y(t) for a step reference; empty fields where they do not apply.
StepMetrics step_metrics(std::span<const double> t, std::span<const double> y, const ReferenceSettings& r,
                         double band_fraction = 0.02);

struct Percentiles {
  double p50 = 0, p90 = 0, p99 = 0, p999 = 0, max = 0;
  std::size_t count = 0;
};
Percentiles percentiles(std::span<const double> values);  // NaNs are ignored

}  // namespace hilnet
