#include "sensors/quantizer.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hilnet::sensors {

BipolarQuantizer::BipolarQuantizer(int bits, double range) : bits_(bits), range_(range) {
  if (bits < 2 || bits > 31) throw std::invalid_argument("quantizer bits must be 2..31, got " + std::to_string(bits));
  if (!(range > 0.0)) throw std::invalid_argument("quantizer range must be > 0, got " + std::to_string(range));
  const double levels = std::ldexp(1.0, bits);
  quantum_ = 2.0 * range / levels;
  max_code_ = static_cast<int32_t>(levels / 2.0 - 1.0);
  min_code_ = -max_code_ - 1;
}

int32_t BipolarQuantizer::to_code(double value, bool* saturated) const noexcept {
  bool sat = false;
  int32_t code = 0;
  if (std::isnan(value)) {
    code = 0;  // callers reject NaN before this; a converter given garbage reads zero
  } else {
    const double c = std::nearbyint(value / quantum_);
    if (c > max_code_) {
      code = max_code_;
      sat = true;
    } else if (c < min_code_) {
      code = min_code_;
      sat = true;
    } else {
      code = static_cast<int32_t>(c);
    }
  }
  if (saturated != nullptr) *saturated = sat;
  return code;
}

}  // namespace hilnet::sensors
