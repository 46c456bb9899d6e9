// Private: the seeded noise generator of the synthetic sequences and scenes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace handtrack::synth::detail {

inline constexpr double kNoisePi = 3.14159265358979323846;

// SplitMix64 (Steele, Lea & Flood 2014): a small, fast generator whose output does not depend
// on the standard library, so a seed gives the same noise everywhere.
class NoiseGenerator {
 public:
  NoiseGenerator(std::uint64_t seed, int frame, std::uint64_t stream)
      : state_(mix(mix(seed ^ 0x6a09e667f3bcc909ULL) +
                   static_cast<std::uint64_t>(static_cast<std::uint32_t>(frame)) *
                       0x9e3779b97f4a7c15ULL +
                   stream * 0xbf58476d1ce4e5b9ULL)) {}

  std::uint64_t next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return mix(state_);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform integer in [0, n), n >= 1.
  std::uint32_t below(std::uint32_t n) {
    const auto v = static_cast<std::uint32_t>(uniform() * static_cast<double>(n));
    return std::min(v, n - 1);
  }
  /// Standard normal (Box–Muller, both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kNoisePi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * kNoisePi * u2);
  }

 private:
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace handtrack::synth::detail
