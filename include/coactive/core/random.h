#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace coactive {

/// The one random engine of the project. Every random choice takes one explicitly, seeded by
/// the caller, so the same seed gives the same result on every run.
using Rng = std::mt19937_64;

/// Uniform double in [lo, hi) computed from the raw engine output (the same on every standard
/// library, unlike std::uniform_real_distribution).
inline double uniform(Rng& rng, double lo, double hi) {
  const double unit = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * unit;
}

/// Standard normal deviate from two uniform draws (Box-Muller), the same on every platform.
inline double standard_normal(Rng& rng) {
  const double u1 = 1.0 - uniform(rng, 0.0, 1.0);  // (0, 1]
  const double u2 = uniform(rng, 0.0, 1.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

/// Seed for a sub-task, derived from a parent seed and an index (SplitMix64 finaliser), so
/// parallel work seeded per item is independent of the thread that runs it.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (index + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace coactive
