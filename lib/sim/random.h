// Counter-based random numbers for the simulator.
//
// Every random quantity is a pure function of (seed, stream, index...), so the output
// is byte-identical for a seed regardless of thread count or evaluation order, and on
// any platform (no std::*_distribution, whose algorithms are implementation-defined).
#pragma once

#include <cmath>
#include <cstdint>

namespace inspectmap::sim {

// SplitMix64 finaliser: a fast 64-bit mix with good avalanche.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// Hash of several keys (order matters).
inline uint64_t HashKeys(uint64_t a, uint64_t b, uint64_t c = 0, uint64_t d = 0) {
  return Mix64(Mix64(Mix64(Mix64(a) ^ b) ^ c) ^ d);
}
// Uniform in [0, 1) from a hash (53 bits).
inline double HashToUniform(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// Sequential generator: uniform and standard normal (Box-Muller) variates.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(Mix64(seed)) {}
  uint64_t NextU64() { return Mix64(state_++); }
  double Uniform() { return HashToUniform(NextU64()); }
  // Standard normal N(0, 1).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  uint64_t state_;
};

// Standard normal quantiles at the centres of 4096 equal-probability bins: a normal
// deviate from 12 bits of a hash (the exact inverse CDF, quantised; |z| <= 3.35)
// without transcendental calls per sample (pixel and depth noise).
class NormalQuantiles {
 public:
  static constexpr int kBits = 12;
  NormalQuantiles() {
    for (int i = 0; i < (1 << kBits); ++i) {
      const double p = (i + 0.5) / (1 << kBits);
      double lo = -10, hi = 10;  // Phi(x) = 0.5 erfc(-x / sqrt 2), by bisection
      for (int k = 0; k < 64; ++k) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      z_[i] = static_cast<float>(0.5 * (lo + hi));
    }
  }
  // The quantile of the low kBits of `bits`.
  float operator()(uint64_t bits) const { return z_[bits & ((1u << kBits) - 1)]; }

 private:
  float z_[1 << kBits];
};
inline const NormalQuantiles& Quantiles() {
  static const NormalQuantiles table;
  return table;
}

}  // namespace inspectmap::sim
