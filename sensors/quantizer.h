// Uniform converters: an N-bit bipolar quantiser and the A/D and D/A built on it.
#pragma once

#include <cstdint>

namespace hilnet::sensors {

// Two's-complement bipolar converter over [-range, +range): code c stands for
// c * quantum with quantum = 2 * range / 2^bits; inputs round to the nearest code
// and saturate at the end codes (-2^(bits-1) and 2^(bits-1) - 1), as real
// converters do.
class BipolarQuantizer {
 public:
  // Not real-time safe: throws std::invalid_argument for bits outside 2..31 or range <= 0.
  BipolarQuantizer(int bits, double range);

  // Real-time safe.
  int32_t to_code(double value, bool* saturated = nullptr) const noexcept;
  double to_value(int32_t code) const noexcept { return code * quantum_; }
  double quantize(double value, bool* saturated = nullptr) const noexcept {
    return to_value(to_code(value, saturated));
  }

  double quantum() const noexcept { return quantum_; }
  int32_t min_code() const noexcept { return min_code_; }
  int32_t max_code() const noexcept { return max_code_; }
  int bits() const noexcept { return bits_; }
  double range() const noexcept { return range_; }

 private:
  int bits_;
  double range_;
  double quantum_;
  int32_t min_code_;
  int32_t max_code_;
};

// A/D converter: volts in, code out (the 16-bit +-5 V IP-HiRes of the thesis).
using Adc = BipolarQuantizer;
// D/A converter: requested volts in, held output volts out (the 12-bit +-10 V IP-DAC).
using Dac = BipolarQuantizer;

}  // namespace hilnet::sensors
