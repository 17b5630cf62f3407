#include "hal/canopen/joint_scale.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace pkc::hal::canopen {
namespace {

constexpr JointScale kScale{1 << 20, 100.0, -1, 0.3};

TEST(JointScale, EveryIncrementRoundTripsExactly)
{
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int32_t> any(std::numeric_limits<std::int32_t>::min(),
                                                  std::numeric_limits<std::int32_t>::max());
  for (int i = 0; i < 200000; ++i) {
    const std::int32_t counts = i < 4 ? std::array<std::int32_t, 4>{0, 1, -1, std::numeric_limits<std::int32_t>::max()}[static_cast<std::size_t>(i)]
                                      : any(rng);
    std::int32_t back = 0;
    ASSERT_TRUE(kScale.position_to_counts(kScale.counts_to_position(counts), back));
    ASSERT_EQ(back, counts);
  }
}

TEST(JointScale, RadiansComeBackWithinHalfAnIncrement)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> q(-3.0, 3.0);
  const double half = 0.5 * kScale.rad_per_count();
  for (int i = 0; i < 100000; ++i) {
    const double angle = q(rng);
    std::int32_t counts = 0;
    ASSERT_TRUE(kScale.position_to_counts(angle, counts));
    // Half an increment plus the double rounding of the conversion (a few ulp of 3 rad).
    ASSERT_LE(std::abs(kScale.counts_to_position(counts) - angle), half + 1e-15);
  }
}

TEST(JointScale, AppliesSignOffsetGearAndRoundsHalfAwayFromZero)
{
  const JointScale scale{4096, 2.0, 1, 0.0};
  std::int32_t counts = 0;
  ASSERT_TRUE(scale.position_to_counts(2.0 * std::numbers::pi, counts));
  EXPECT_EQ(counts, 8192);  // one joint turn = gear ratio x counts per revolution
  // 2.5 increments and -2.5 increments: ties go away from zero.
  ASSERT_TRUE(scale.position_to_counts(2.5 * scale.rad_per_count(), counts));
  EXPECT_EQ(counts, 3);
  ASSERT_TRUE(scale.position_to_counts(-2.5 * scale.rad_per_count(), counts));
  EXPECT_EQ(counts, -3);
  const JointScale reversed{4096, 2.0, -1, 1.0};
  ASSERT_TRUE(reversed.position_to_counts(1.0 + std::numbers::pi, counts));
  EXPECT_EQ(counts, -4096);
}

TEST(JointScale, RefusesValuesOutsideInt32)
{
  std::int32_t counts = 77;
  EXPECT_FALSE(kScale.position_to_counts(200.0, counts));  // 200 rad is 3.3e9 increments
  EXPECT_FALSE(kScale.position_to_counts(std::numeric_limits<double>::quiet_NaN(), counts));
  EXPECT_FALSE(kScale.velocity_to_counts(std::numeric_limits<double>::infinity(), counts));
  EXPECT_EQ(counts, 77);
}

TEST(JointScale, VelocityUsesTheSameScaleWithoutOffset)
{
  std::int32_t counts = 0;
  ASSERT_TRUE(kScale.velocity_to_counts(1.0, counts));
  EXPECT_EQ(counts, -static_cast<std::int32_t>(std::llround(kScale.counts_per_rad())));
  EXPECT_NEAR(kScale.counts_to_velocity(counts), 1.0, kScale.rad_per_count());
}

}  // namespace
}  // namespace pkc::hal::canopen
