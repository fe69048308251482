// Seeded random numbers that are the same on every platform: std::mt19937_64's output is
// fixed by the standard, but std::normal_distribution and friends are not (libstdc++ and
// libc++ — native and wasm — draw different numbers), so the transforms live here.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace avhmm {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  // Uniform integer in [0, n), n > 0 (tiny modulo bias is irrelevant for n ≪ 2^64).
  std::uint64_t below(std::uint64_t n) { return engine_() % n; }
  // Standard normal by Box-Muller (both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * 3.14159265358979323846 * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace avhmm
