// Frequency response and stability margins. Not real-time safe.
#pragma once

#include "controller_client/c2d.h"

#include <complex>
#include <functional>
#include <optional>
#include <vector>

namespace hilnet::design {

// Response of a SISO transfer function at w rad/s: s = jw, or z = e^(jwTs) when Ts > 0.
std::complex<double> freqresp(const TransferFunction& tf, double w_rad_s);

struct Margins {
  std::optional<double> gain_margin_db;          // at the phase crossover (phase -180 deg)
  std::optional<double> phase_crossover_rad_s;
  std::optional<double> phase_margin_deg;        // at the gain crossover (|L| = 1)
  std::optional<double> gain_crossover_rad_s;
  std::optional<double> delay_margin_s;          // phase margin / gain crossover frequency
};

// Margins of a loop transmission L(jw) over [w_min, w_max]: the smallest gain
// margin over all phase crossovers, the smallest phase (and delay) margin over
// all gain crossovers. Crossings are bracketed on a log grid, then bisected.
Margins margins(const std::function<std::complex<double>(double)>& loop, double w_min_rad_s, double w_max_rad_s);
Margins margins(const TransferFunction& loop);  // a decade-wide default band

}  // namespace hilnet::design
