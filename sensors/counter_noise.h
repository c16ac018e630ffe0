// Counter-based Gaussian noise: a pure function of a seed and a key (a sample
// time, a channel), so a run gives the same noise in every loop mode and no
// generator state has to live in an immutable plant model. Real-time safe.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace hilnet::sensors {

inline uint64_t splitmix64(uint64_t z) noexcept {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// A normal draw of standard deviation std_dev for (seed, key), by Box-Muller
// on two hashed uniforms.
inline double counter_gaussian(uint64_t seed, uint64_t key, double std_dev) noexcept {
  const uint64_t a = splitmix64(seed ^ splitmix64(key));
  const uint64_t b = splitmix64(a);
  const double u1 = (static_cast<double>(a >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;
  return std_dev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace hilnet::sensors
