#pragma once
// Inner product of two contiguous arrays with four independent partial sums. A single running
// sum is bound by the latency of the floating-point add (the compiler may not reassociate it);
// four sums in a fixed order pipeline and vectorise, and give the same bits on every run.

#include <cstddef>

namespace pkc::linalg {

// Unsigned indices with the block count computed up front: with a signed `i + 4 <= n` test, gcc 12
// for 32-bit arm reasons about overflow of i and rejects the tail loop under
// -Werror=aggressive-loop-optimizations.
[[nodiscard]] inline double dot(const double* a, const double* b, int n)
{
  double s0 = 0.0;
  double s1 = 0.0;
  double s2 = 0.0;
  double s3 = 0.0;
  const std::size_t count = n > 0 ? static_cast<std::size_t>(n) : 0U;
  const std::size_t blocked = count - count % 4U;
  for (std::size_t i = 0; i < blocked; i += 4U) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (std::size_t i = blocked; i < count; ++i) {
    s0 += a[i] * b[i];
  }
  return (s0 + s1) + (s2 + s3);
}

// dot(a, b, n) for a b that is zero outside the ascending indices idx[0..count): the same bits,
// since each nonzero term goes to the partial sum dot() gives it, in dot()'s order, and a zero
// term leaves a partial sum unchanged (a finite). O(count) instead of O(n).
[[nodiscard]] inline double sparse_dot(const double* a, const double* b, int n, const int* idx, int count)
{
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  const int blocked = n > 0 ? n - n % 4 : 0;
  for (int j = 0; j < count; ++j) {
    const int i = idx[j];
    s[i < blocked ? i % 4 : 0] += a[i] * b[i];
  }
  return (s[0] + s[1]) + (s[2] + s[3]);
}

}  // namespace pkc::linalg
