#pragma once
// Reproducible random test data for the quasi-Newton tests (SplitMix64, seeded per case).

#include "optim/splitmix64.hpp"
#include "optim/types.hpp"

#include <cstdint>

namespace pkc::test {

// Entries uniform in [a, b).
template <int n>
optim::Vector<n> random_vector(std::uint64_t seed, double a, double b)
{
  SplitMix64 rng(seed);
  optim::Vector<n> v;
  for (int i = 0; i < n; ++i) {
    v(i) = rng.uniform(a, b);
  }
  return v;
}

// M M^T + I/2 with |M_ij| <= 1: symmetric positive definite of order 1, eigenvalues in
// [0.5, n + 0.5], so the condition number stays below about 2 n + 1.
template <int n>
optim::Matrix<n, n> random_spd(std::uint64_t seed)
{
  SplitMix64 rng(seed);
  optim::Matrix<n, n> M;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      M(i, j) = rng.uniform(-1.0, 1.0);
    }
  }
  return M * M.transpose() + 0.5 * optim::Matrix<n, n>::Identity();
}

}  // namespace pkc::test
