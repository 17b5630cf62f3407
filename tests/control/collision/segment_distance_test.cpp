// Sphere-sphere, sphere-capsule and capsule-capsule distances against the references of
// reference_distance.hpp on thousands of random pairs, and the documented degenerate cases.

#include "control/collision/distance.hpp"
#include "tests/control/collision/random_shapes.hpp"
#include "tests/control/collision/reference_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pkc::collision {
namespace {

using test::SegmentCase;
using test::ShapeSampler;

// The references converge to round-off (golden section to an interval of 1e-17 on functions with
// Lipschitz constant < 4); 1e-9 is the bar for the exact cases.
constexpr double kExact = 1e-9;
constexpr int kPairsPerCase = 1000;

TEST(SphereSphere, DistanceIsCentreDistanceMinusRadii)
{
  ShapeSampler rng(1);
  for (int i = 0; i < kPairsPerCase; ++i) {
    const Sphere a{rng.point(), rng.uniform(0.0, 0.5)};
    const Sphere b{rng.point(), rng.uniform(0.0, 0.5)};
    const SignedDistance d = distance(a, b);
    EXPECT_NEAR(d.distance, (a.centre - b.centre).norm() - a.radius - b.radius, kExact);
    EXPECT_NEAR((d.point_b - d.point_a - d.core_distance * d.normal).norm(), 0.0, kExact);
  }
}

TEST(SphereSphere, TouchingSpheresHaveZeroDistance)
{
  const SignedDistance d = distance(Sphere{{0.0, 0.0, 0.0}, 0.5}, Sphere{{0.0, 1.0, 0.0}, 0.5});
  EXPECT_EQ(d.distance, 0.0);
  EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d::UnitY()));
}

TEST(SphereSphere, CoincidentCentresTakePlusXAndFullOverlapDepth)
{
  const SignedDistance d = distance(Sphere{{0.3, 0.2, 0.1}, 0.2}, Sphere{{0.3, 0.2, 0.1}, 0.1});
  EXPECT_DOUBLE_EQ(d.distance, -0.3);
  EXPECT_EQ(d.normal, Eigen::Vector3d::UnitX());
}

TEST(SphereCapsule, MatchesGoldenSectionReference)
{
  ShapeSampler rng(2);
  for (int i = 0; i < kPairsPerCase; ++i) {
    const Sphere s{rng.point(), rng.uniform(0.0, 0.3)};
    Capsule c{rng.point(), rng.point(), rng.uniform(0.0, 0.3)};
    if (i % 10 == 0) {
      c.b = c.a;
    }
    const double reference = test::golden_point_segment(s.centre, c.a, c.b) - s.radius - c.radius;
    const SignedDistance d = distance(s, c);
    EXPECT_NEAR(d.distance, reference, kExact) << "pair " << i;
    EXPECT_NEAR((d.point_b - test::lerp(c.a, c.b, d.t_b)).norm(), 0.0, kExact);
  }
}

TEST(SphereCapsule, PointOnTheAxisTakesANormalPerpendicularToIt)
{
  const Capsule c{{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 0.1};
  const SignedDistance d = distance(Sphere{{0.0, 0.0, 0.25}, 0.05}, c);
  EXPECT_DOUBLE_EQ(d.distance, -0.15);
  EXPECT_NEAR(d.normal.norm(), 1.0, 1e-15);
  EXPECT_NEAR(d.normal.z(), 0.0, 1e-15);
}

TEST(CapsuleCapsule, MatchesGoldenSectionReferenceInEveryCase)
{
  ShapeSampler rng(3);
  for (int c = 0; c < static_cast<int>(SegmentCase::count); ++c) {
    for (int i = 0; i < kPairsPerCase; ++i) {
      const test::SegmentPair s = rng.segments(static_cast<SegmentCase>(c));
      const Capsule a{s.a0, s.a1, rng.uniform(0.0, 0.2)};
      const Capsule b{s.b0, s.b1, rng.uniform(0.0, 0.2)};
      const double reference = test::golden_segment_segment(s.a0, s.a1, s.b0, s.b1) - a.radius - b.radius;
      const SignedDistance d = distance(a, b);
      ASSERT_NEAR(d.distance, reference, kExact) << "case " << c << " pair " << i;
      ASSERT_NEAR((d.point_a - test::lerp(s.a0, s.a1, d.t_a)).norm(), 0.0, kExact);
      ASSERT_NEAR((d.point_b - test::lerp(s.b0, s.b1, d.t_b)).norm(), 0.0, kExact);
      ASSERT_NEAR(d.normal.norm(), 1.0, 1e-12);
    }
  }
}

TEST(CapsuleCapsule, MatchesDenseSamplingWithinItsResolution)
{
  ShapeSampler rng(4);
  constexpr int n = 200;
  for (int c = 0; c < static_cast<int>(SegmentCase::count); ++c) {
    for (int i = 0; i < 100; ++i) {
      const test::SegmentPair s = rng.segments(static_cast<SegmentCase>(c));
      const double resolution = ((s.a1 - s.a0).norm() + (s.b1 - s.b0).norm()) / (2.0 * n);
      const double sampled = test::sampled_segment_segment(s.a0, s.a1, s.b0, s.b1, n);
      const double exact = distance(Capsule{s.a0, s.a1, 0.0}, Capsule{s.b0, s.b1, 0.0}).distance;
      // Every sample pair is a pair of points of the volumes, so sampling can only overestimate.
      EXPECT_LE(exact, sampled + 1e-12) << "case " << c << " pair " << i;
      EXPECT_GE(exact, sampled - resolution - 1e-12) << "case " << c << " pair " << i;
    }
  }
}

TEST(CapsuleCapsule, ParallelOverlapWitnessIsTheMiddleOfTheOverlap)
{
  // A spans x in [0, 1], B spans x in [0.4, 2] at height 0.5: overlap [0.4, 1], middle 0.7.
  const SignedDistance d = distance(Capsule{{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0.1},
                                    Capsule{{0.4, 0.5, 0.0}, {2.0, 0.5, 0.0}, 0.1});
  EXPECT_NEAR(d.distance, 0.3, 1e-15);
  EXPECT_NEAR(d.t_a, 0.7, 1e-15);
  EXPECT_NEAR(d.point_b.x(), 0.7, 1e-15);
  EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d::UnitY()));
}

TEST(CapsuleCapsule, AntiparallelOverlapWitnessIsTheMiddleOfTheOverlap)
{
  const SignedDistance d = distance(Capsule{{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0.0},
                                    Capsule{{0.8, 0.0, 0.2}, {-0.4, 0.0, 0.2}, 0.0});
  EXPECT_NEAR(d.distance, 0.2, 1e-15);
  EXPECT_NEAR(d.t_a, 0.4, 1e-15);
}

TEST(CapsuleCapsule, CollinearOverlapHasZeroCoreDistanceAndAPerpendicularNormal)
{
  const SignedDistance d = distance(Capsule{{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0.1},
                                    Capsule{{0.5, 0.0, 0.0}, {3.0, 0.0, 0.0}, 0.2});
  EXPECT_EQ(d.core_distance, 0.0);
  EXPECT_DOUBLE_EQ(d.distance, -0.3);
  EXPECT_NEAR(d.t_a, 0.75, 1e-15);
  EXPECT_NEAR(d.normal.x(), 0.0, 1e-15);
  EXPECT_NEAR(d.normal.norm(), 1.0, 1e-15);
}

TEST(CapsuleCapsule, CrossingSegmentsTakeTheCrossProductNormal)
{
  const SignedDistance d = distance(Capsule{{-1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0.1},
                                    Capsule{{0.0, -1.0, 0.0}, {0.0, 1.0, 0.0}, 0.1});
  EXPECT_EQ(d.core_distance, 0.0);
  EXPECT_DOUBLE_EQ(d.distance, -0.2);
  EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_DOUBLE_EQ(d.t_a, 0.5);
  EXPECT_DOUBLE_EQ(d.t_b, 0.5);
}

TEST(CapsuleCapsule, ZeroLengthSegmentsReduceToPointQueries)
{
  const Eigen::Vector3d p(0.2, 0.3, 0.4);
  const Capsule point_capsule{p, p, 0.05};
  const Capsule segment{{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0.05};
  const SignedDistance d = distance(point_capsule, segment);
  EXPECT_NEAR(d.distance, 0.5 - 0.1, 1e-15);
  EXPECT_NEAR(d.t_b, 0.2, 1e-15);
  const SignedDistance e = distance(segment, point_capsule);
  EXPECT_NEAR(e.distance, 0.4, 1e-15);
  EXPECT_NEAR(e.t_a, 0.2, 1e-15);
  EXPECT_NEAR(distance(point_capsule, point_capsule).distance, -0.1, 1e-15);
}

TEST(CapsuleCapsule, CapsuleInsideALargerCapsuleHasTheDepthOfItsCore)
{
  // Inner axis 0.05 from the outer axis: depth = radii sum minus core distance.
  const SignedDistance d = distance(Capsule{{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0.5},
                                    Capsule{{0.3, 0.05, 0.0}, {0.6, 0.05, 0.0}, 0.1});
  EXPECT_NEAR(d.distance, 0.05 - 0.6, 1e-15);
}

}  // namespace
}  // namespace pkc::collision
