#pragma once
// Bit-for-bit comparison of recorded streams and plans, for the determinism tests.

#include "control/pkc/nullspace_plan.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace pkc::test {

inline bool bit_identical(const std::vector<double>& a, const std::vector<double>& b)
{
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

template <int N, int K>
bool bit_identical(const NullspacePlan<N, K>& a, const NullspacePlan<N, K>& b)
{
  if (a.start_ns != b.start_ns || a.node_spacing_ns != b.node_spacing_ns || a.node_count != b.node_count ||
      a.sequence != b.sequence) {
    return false;
  }
  for (std::size_t k = 0; k < a.u.size(); ++k) {
    if (std::memcmp(a.u[k].data(), b.u[k].data(), sizeof(double) * N) != 0) {
      return false;
    }
  }
  return true;
}

// Two recorded runs (a `targets` stream and the published `plans`) equal bit for bit; names the
// first plan that differs.
template <typename Run>
::testing::AssertionResult runs_bit_identical(const Run& a, const Run& b)
{
  if (a.plans.size() != b.plans.size()) {
    return ::testing::AssertionFailure() << a.plans.size() << " vs " << b.plans.size() << " plans";
  }
  for (std::size_t i = 0; i < a.plans.size(); ++i) {
    if (!bit_identical(a.plans[i], b.plans[i])) {
      return ::testing::AssertionFailure() << "plan " << i << " differs";
    }
  }
  if (!bit_identical(a.targets, b.targets)) {
    return ::testing::AssertionFailure() << "joint target streams differ";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace pkc::test
