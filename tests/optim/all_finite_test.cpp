// The blocked finiteness check the SQP runs over every function value and derivative it is handed.

#include "optim/linalg/all_finite.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>

namespace {

constexpr int length = 37;  // two blocks of sixteen and a tail of five

TEST(LinalgAllFinite, FindsEveryNonFiniteValueInEveryPositionAndTailLength)
{
  const std::array<double, 3> non_finite = {std::numeric_limits<double>::quiet_NaN(),
                                            std::numeric_limits<double>::infinity(),
                                            -std::numeric_limits<double>::infinity()};
  for (int len = 0; len <= length; ++len) {
    std::array<double, length> a{};
    for (int i = 0; i < length; ++i) {
      a[static_cast<std::size_t>(i)] = (i % 2 == 0 ? 1.0 : -1.0) * (1.0 + i);
    }
    EXPECT_TRUE(pkc::linalg::all_finite(a.data(), len)) << "length " << len;
    for (int pos = 0; pos < len; ++pos) {
      for (const double bad : non_finite) {
        std::array<double, length> b = a;
        b[static_cast<std::size_t>(pos)] = bad;
        EXPECT_FALSE(pkc::linalg::all_finite(b.data(), len)) << "length " << len << ", " << bad << " at " << pos;
      }
    }
    if (len < length) {
      a[static_cast<std::size_t>(len)] = std::numeric_limits<double>::quiet_NaN();
      EXPECT_TRUE(pkc::linalg::all_finite(a.data(), len)) << "reads past length " << len;
    }
  }
}

TEST(LinalgAllFinite, AcceptsTheExtremesOfTheFiniteRange)
{
  std::array<double, length> a{};
  a.fill(std::numeric_limits<double>::max());
  a[3] = -std::numeric_limits<double>::max();
  a[20] = std::numeric_limits<double>::denorm_min();
  a[33] = -0.0;
  EXPECT_TRUE(pkc::linalg::all_finite(a.data(), length));
}

}  // namespace
