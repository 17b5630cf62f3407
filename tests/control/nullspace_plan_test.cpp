// Interpolation of a plan to the servo rate (seed eq. 11a).

#include "control/pkc/nullspace_plan.hpp"

#include <gtest/gtest.h>

#include <array>
#include <new>

namespace pkc {
namespace {

using Plan = NullspacePlan<2, 4>;

Plan linear_plan()
{
  Plan p;
  p.start_ns = 1'000'000'000;
  p.node_spacing_ns = 100'000'000;
  p.node_count = 4;
  for (int k = 0; k < 4; ++k) {
    p.u[static_cast<std::size_t>(k)] = Eigen::Vector2d(0.5 * k, 2.0 - k);  // u linear in t
  }
  return p;
}

// Nodes past node_count are copied with the plan and compared bit for bit by the determinism
// tests, so a new plan holds zeros, whatever the memory held before (here all bits set: NaN).
TEST(NullspacePlan, StartsWithEveryControlZero)
{
  alignas(Plan) std::array<unsigned char, sizeof(Plan)> storage;
  storage.fill(0xFF);
  // Default-initialised, as `Plan p;` is: value-initialisation (`Plan()`) would zero the storage
  // first whatever the member initialiser does.
  const Plan* plan = new (storage.data()) Plan;
  for (const Eigen::Vector2d& u : plan->u) {
    EXPECT_TRUE(u.isZero(0.0));
  }
  plan->~Plan();
}

TEST(NullspacePlanInterpolation, PassesThroughEveryNode)
{
  const Plan p = linear_plan();
  for (int k = 0; k < 4; ++k) {
    const auto u = interpolate(p, p.start_ns + k * p.node_spacing_ns);
    EXPECT_EQ(u, p.u[static_cast<std::size_t>(k)]);
  }
}

TEST(NullspacePlanInterpolation, IsExactForLinearControls)
{
  const Plan p = linear_plan();
  for (std::int64_t dt = 0; dt <= 300'000'000; dt += 1'000'000) {
    const double t = static_cast<double>(dt) * 1e-9;
    const auto u = interpolate(p, p.start_ns + dt);
    EXPECT_NEAR(u(0), 5.0 * t, 1e-12);
    EXPECT_NEAR(u(1), 2.0 - 10.0 * t, 1e-12);
  }
}

TEST(NullspacePlanInterpolation, IsContinuousAcrossNodes)
{
  Plan p = linear_plan();
  p.u[2] = Eigen::Vector2d(7.0, -3.0);  // a kink at node 2
  const std::int64_t t2 = p.start_ns + 2 * p.node_spacing_ns;
  const auto before = interpolate(p, t2 - 1);
  const auto at = interpolate(p, t2);
  const auto after = interpolate(p, t2 + 1);
  EXPECT_LT((before - at).norm(), 1e-6);
  EXPECT_LT((after - at).norm(), 1e-6);
}

TEST(NullspacePlanInterpolation, HoldsTheEndValuesOutsideTheCoveredInterval)
{
  const Plan p = linear_plan();
  EXPECT_EQ(interpolate(p, 0), p.u[0]);
  EXPECT_EQ(interpolate(p, p.end_ns() + 5'000'000), p.u[3]);
  EXPECT_TRUE(p.covers(p.end_ns()));
  EXPECT_FALSE(p.covers(p.end_ns() + 1));
}

// A plan whose nodes are not spaced (a corrupt or unset h_PKC) must not divide by zero: it
// covers its start alone, so it holds u_0 up to the start and the last node after it.
TEST(NullspacePlanInterpolation, APlanWithoutNodeSpacingHoldsItsEndValues)
{
  for (const std::int64_t spacing : {std::int64_t{0}, std::int64_t{-100'000'000}}) {
    Plan p = linear_plan();
    p.node_spacing_ns = spacing;
    EXPECT_EQ(interpolate(p, p.start_ns), p.u[0]);
    EXPECT_EQ(interpolate(p, p.start_ns + 1), p.u[3]);
  }
}

}  // namespace
}  // namespace pkc
