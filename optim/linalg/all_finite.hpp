#pragma once
// Whether every entry of a contiguous array is finite. x * 0 is 0 for finite x and NaN for NaN
// and +-infinity, so one sum of the products answers it without a branch per entry. A block of
// sixteen partial sums keeps the adds pipelined and vectorised (the compiler may not reassociate
// one running sum): on a 928 x 156 constraint Jacobian this halves the check against Eigen's sum.

#include <Eigen/Core>

#include <cstddef>

namespace pkc::linalg {

// Unsigned indices with the block count computed up front, as in dot().
[[nodiscard]] inline bool all_finite(const double* a, int n)
{
  using Block = Eigen::Array<double, 16, 1>;
  constexpr std::size_t lanes = 16U;
  Block sums = Block::Zero();
  const std::size_t count = n > 0 ? static_cast<std::size_t>(n) : 0U;
  const std::size_t blocked = count - count % lanes;
  for (std::size_t i = 0; i < blocked; i += lanes) {
    sums += Eigen::Map<const Block>(a + i) * 0.0;
  }
  double total = sums.sum();
  for (std::size_t i = blocked; i < count; ++i) {
    total += a[i] * 0.0;
  }
  return total == 0.0;
}

}  // namespace pkc::linalg
