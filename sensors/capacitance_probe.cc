#include "sensors/capacitance_probe.h"

#include <cmath>

namespace hilnet::sensors {

double CapacitanceProbe::volts(double x) const noexcept {
  const double ax = std::fabs(x);
  if (ax <= rolloff_start_m) return gain_v_per_m * x;
  const double v_start = gain_v_per_m * rolloff_start_m;
  const double headroom = gain_v_per_m * (range_m - rolloff_start_m);
  // Slope at the knee equals gain_v_per_m, so the curve is C1-continuous.
  const double v = v_start + headroom * std::tanh(gain_v_per_m * (ax - rolloff_start_m) / headroom);
  return x < 0 ? -v : v;
}

}  // namespace hilnet::sensors
