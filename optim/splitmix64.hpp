#pragma once
// SplitMix64 (Steele, Lea & Flood 2014), the generator the benchmark definitions fix
// (shared/spec/benchmarks.md) so random trajectories are reproducible across implementations.

#include <cstdint>

namespace pkc {

class SplitMix64 {
public:
  explicit constexpr SplitMix64(std::uint64_t seed) : x_(seed) {}

  constexpr std::uint64_t next()
  {
    x_ += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = x_;
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }

  // a + (b - a) * (next() >> 11) * 2^-53
  constexpr double uniform(double a, double b)
  {
    return a + (b - a) * static_cast<double>(next() >> 11U) * 0x1.0p-53;
  }

private:
  std::uint64_t x_;
};

}  // namespace pkc
