// A stepped sine, as a dynamic signal analyser sweeps one (thesis Fig. 3-6):
// one frequency at a time, some cycles to let the loop settle, then whole
// cycles to measure. Each frequency is nudged so that its measuring window is
// a whole number of cycles in a whole number of samples, so a single-bin DFT
// over the window has no leakage. Built outside the loop; value() is
// real-time safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace hilnet {

struct SteppedSineSettings {
  double amplitude_v = 0.05;
  // The amplitude at the last frequency (0: the same): in between it goes
  // log-linearly with frequency, as an analyser's amplitude shaping does, so
  // the high frequencies, where the controller's gain is high, do not drive
  // the actuators into saturation.
  double end_amplitude_v = 0.0;
  std::vector<double> frequencies_hz;   // as asked (before the nudge)
  double settle_cycles = 5;
  double measure_cycles = 10;
  double start_s = 0.5;                 // the loop settles first
};

struct SineSegment {
  double frequency_hz = 0;               // as used
  double amplitude_v = 0;
  uint64_t first_sample = 0;             // the segment (and its phase) starts here
  uint64_t measure_first_sample = 0;     // the measuring window: [measure_first, end)
  uint64_t end_sample = 0;
};

class SteppedSine {
 public:
  SteppedSine() = default;
  // Not real-time safe.
  SteppedSine(const SteppedSineSettings& s, double sample_period_s) : T_(sample_period_s) {
    uint64_t k = static_cast<uint64_t>(std::llround(s.start_s / T_));
    const double f_first = s.frequencies_hz.empty() ? 1.0 : s.frequencies_hz.front();
    const double f_last = s.frequencies_hz.empty() ? 1.0 : s.frequencies_hz.back();
    const double end_v = s.end_amplitude_v > 0.0 ? s.end_amplitude_v : s.amplitude_v;
    for (double f : s.frequencies_hz) {
      const double u = f_last != f_first ? std::log(f / f_first) / std::log(f_last / f_first) : 0.0;
      const double amplitude = s.amplitude_v * std::pow(end_v / s.amplitude_v, u);
      const auto measure = static_cast<uint64_t>(std::max(1.0, std::round(s.measure_cycles / (f * T_))));
      const double used = s.measure_cycles / (static_cast<double>(measure) * T_);
      const auto settle = static_cast<uint64_t>(std::round(s.settle_cycles / (used * T_)));
      segments_.push_back({used, amplitude, k, k + settle, k + settle + measure});
      k += settle + measure;
    }
  }

  bool empty() const noexcept { return segments_.empty(); }
  const std::vector<SineSegment>& segments() const noexcept { return segments_; }
  double end_s() const noexcept { return segments_.empty() ? 0.0 : static_cast<double>(segments_.back().end_sample) * T_; }

  // The source voltage at time t_s (zero outside the sweep).
  double value(double t_s) const noexcept {
    if (segments_.empty()) return 0.0;
    const double k = t_s / T_;
    // Segments are in time order; a sweep has a few dozen of them.
    for (const SineSegment& g : segments_) {
      if (k < static_cast<double>(g.first_sample)) return 0.0;
      if (k < static_cast<double>(g.end_sample)) {
        const double tau = t_s - static_cast<double>(g.first_sample) * T_;
        return g.amplitude_v * std::sin(2.0 * std::numbers::pi * g.frequency_hz * tau);
      }
    }
    return 0.0;
  }

 private:
  double T_ = 1.0;
  std::vector<SineSegment> segments_;
};

}  // namespace hilnet
