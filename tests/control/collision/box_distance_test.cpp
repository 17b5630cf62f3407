// Sphere-rounded-box and capsule-rounded-box distances against the references, inside and out.

#include "control/collision/distance.hpp"
#include "tests/control/collision/random_shapes.hpp"
#include "tests/control/collision/reference_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pkc::collision {
namespace {

using test::ShapeSampler;

constexpr double kExact = 1e-9;

RoundedBox random_box(ShapeSampler& rng)
{
  RoundedBox b;
  b.centre = rng.point(0.5);
  b.rotation = rng.rotation();
  b.half_extents = Eigen::Vector3d(rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5));
  b.radius = rng.uniform(0.0, 0.2);
  return b;
}

test::ReferenceBox reference(const RoundedBox& b) { return {b.centre, b.rotation, b.half_extents}; }

TEST(SphereBox, MatchesTheClosedFormInsideAndOutside)
{
  ShapeSampler rng(11);
  int inside = 0;
  for (int i = 0; i < 4000; ++i) {
    const RoundedBox box = random_box(rng);
    Sphere s{rng.point(), rng.uniform(0.0, 0.2)};
    if (i % 2 == 0) {  // half the centres inside the box core
      s.centre = reference(box).point(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    }
    const double core = test::exact_point_box(reference(box), s.centre);
    inside += core < 0.0 ? 1 : 0;
    const SignedDistance d = distance(s, box);
    ASSERT_NEAR(d.distance, core - s.radius - box.radius, kExact) << "pair " << i;
    ASSERT_NEAR((d.point_b - d.point_a - d.core_distance * d.normal).norm(), 0.0, kExact);
  }
  EXPECT_GT(inside, 1000);  // the inside branch is exercised
}

TEST(SphereBox, MatchesSurfaceSamplingWithinItsResolution)
{
  ShapeSampler rng(12);
  constexpr int n = 100;
  for (int i = 0; i < 300; ++i) {
    const RoundedBox box = random_box(rng);
    const Eigen::Vector3d p = rng.point();
    // Nearest surface sample is within half a cell diagonal of the nearest surface point.
    const double resolution = box.half_extents.norm() / n;
    const double sampled = test::sampled_point_box(reference(box), p, n);
    const double exact = closest_points_point_box(p, box).core_distance;
    EXPECT_NEAR(exact, sampled, resolution + 1e-12) << "pair " << i;
  }
}

TEST(SphereBox, CentreInsideReportsTheNearestFaceAndItsOutwardNormal)
{
  RoundedBox box;
  box.half_extents = {1.0, 0.5, 0.25};
  box.radius = 0.1;
  const SignedDistance d = distance(Sphere{{0.2, -0.4, 0.0}, 0.05}, box);
  EXPECT_NEAR(d.core_distance, -0.1, 1e-15);  // nearest face y = -0.5
  EXPECT_NEAR(d.distance, -0.25, 1e-15);
  EXPECT_TRUE(d.normal.isApprox(Eigen::Vector3d::UnitY()));  // from the point towards the box's inside
  EXPECT_TRUE(d.point_b.isApprox(Eigen::Vector3d(0.2, -0.5, 0.0)));
}

TEST(CapsuleBox, MatchesGoldenSectionReference)
{
  ShapeSampler rng(13);
  int piercing = 0;
  for (int i = 0; i < 4000; ++i) {
    RoundedBox box = random_box(rng);
    if (i % 7 == 0) {
      box.half_extents.z() = 0.0;  // rectangle-swept sphere
    }
    Capsule c{rng.point(), rng.point(), rng.uniform(0.0, 0.2)};
    if (i % 11 == 0) {
      c.b = c.a;
    }
    if (i % 13 == 0) {
      c.b = c.a + (c.b - c.a).norm() * box.rotation.col(i % 3);  // parallel to a box axis
    }
    const double core = test::golden_segment_box(c.a, c.b, reference(box));
    piercing += core < 0.0 ? 1 : 0;
    const SignedDistance d = distance(c, box);
    ASSERT_NEAR(d.distance, core - c.radius - box.radius, kExact) << "pair " << i;
    ASSERT_NEAR((d.point_a - test::lerp(c.a, c.b, d.t_a)).norm(), 0.0, kExact);
    if (d.core_distance >= 0.0) {
      ASSERT_NEAR((d.point_b - d.point_a - d.core_distance * d.normal).norm(), 0.0, kExact);
      ASSERT_NEAR(d.normal.norm(), 1.0, 1e-12);
    }
  }
  EXPECT_GT(piercing, 100);
}

TEST(CapsuleBox, NormalIsTheDistanceGradientUnderTranslationAlsoWhenPiercing)
{
  ShapeSampler rng(15);
  int piercing = 0;
  for (int i = 0; i < 2000; ++i) {
    RoundedBox box = random_box(rng);
    box.centre *= 0.3;
    const Eigen::Vector3d a = rng.point(0.6);
    const Capsule c{a, a + rng.point(0.4), 0.0};
    const SignedDistance d = distance(c, box);
    Eigen::Vector3d gradient;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d step = 1e-6 * Eigen::Vector3d::Unit(k);
      gradient(k) = (distance(Capsule{c.a + step, c.b + step, 0.0}, box).distance -
                     distance(Capsule{c.a - step, c.b - step, 0.0}, box).distance) /
                    2e-6;
    }
    piercing += d.core_distance < 0.0 ? 1 : 0;
    // Central differences of a piecewise-quadratic function: exact up to round-off (1e-10) away
    // from the measure-zero set where the witness jumps.
    EXPECT_NEAR((gradient + d.normal).norm(), 0.0, 1e-6) << "pair " << i << " core " << d.core_distance << " t " << d.t_a << " n " << d.normal.transpose() << " g " << gradient.transpose() << " h " << box.half_extents.transpose();
  }
  EXPECT_GT(piercing, 100);
}

TEST(CapsuleBox, MatchesDenseSamplingWithinItsResolution)
{
  ShapeSampler rng(14);
  constexpr int n_segment = 100;
  constexpr int n_face = 40;
  for (int i = 0; i < 100; ++i) {
    const RoundedBox box = random_box(rng);
    const Capsule c{rng.point(), rng.point(), 0.0};
    // The signed distance to the box is 1-Lipschitz: half the segment spacing plus the face cells.
    const double resolution = (c.b - c.a).norm() / (2.0 * n_segment) + box.half_extents.norm() / n_face;
    const double sampled = test::sampled_segment_box(c.a, c.b, reference(box), n_segment, n_face);
    EXPECT_NEAR(closest_points_segment_box(c.a, c.b, box).core_distance, sampled, resolution + 1e-12) << "pair " << i;
  }
}

TEST(CapsuleBox, SegmentThroughTheCentreReportsItsDeepestPoint)
{
  RoundedBox box;
  box.half_extents = {0.5, 0.5, 0.5};
  const SignedDistance d = distance(Capsule{{-2.0, 0.0, 0.1}, {2.0, 0.0, 0.1}, 0.0}, box);
  EXPECT_NEAR(d.core_distance, -0.4, 1e-15);  // points with |x| <= 0.1 are 0.4 deep
  EXPECT_TRUE(d.normal.isApprox(-Eigen::Vector3d::UnitZ()) || d.normal.isApprox(Eigen::Vector3d::UnitX()) ||
              d.normal.isApprox(-Eigen::Vector3d::UnitX()));
}

TEST(CapsuleBox, ParallelToAFaceTheWitnessIsTheMiddleOfTheFlatInterval)
{
  RoundedBox box;
  box.half_extents = {0.5, 0.5, 0.5};
  // x from -1 to 0.3 at height 1: every point above the face (x in [-0.5, 0.3]) is 0.5 away.
  const Eigen::Vector3d a0{-1.0, 0.0, 1.0};
  const Eigen::Vector3d a1{0.3, 0.0, 1.0};
  const SignedDistance d = closest_points_segment_box(a0, a1, box);
  EXPECT_NEAR(d.core_distance, 0.5, 1e-15);
  EXPECT_NEAR(d.point_a.x(), -0.1, 1e-15);
  EXPECT_TRUE(d.normal.isApprox(-Eigen::Vector3d::UnitZ()));
}

TEST(CapsuleBox, ParallelToAFaceTheEndpointDerivativeIsTheMeanOfBothSides)
{
  // Lifting one end of a segment parallel to a face leaves the distance to the other end; lowering
  // it shortens it at the full rate. The envelope gradient of distance_gradient.hpp, -(1 - t) n for
  // the first endpoint, then equals the central difference, the mean of the one-sided slopes.
  ShapeSampler rng(16);
  for (int i = 0; i < 200; ++i) {
    RoundedBox box = random_box(rng);
    box.half_extents += Eigen::Vector3d::Constant(0.1);
    const int k = i % 3;
    const int j = (k + 1) % 3;
    const double side = i % 2 == 0 ? 1.0 : -1.0;
    Eigen::Vector3d l0 = Eigen::Vector3d::Zero();
    Eigen::Vector3d l1 = Eigen::Vector3d::Zero();
    l0(k) = l1(k) = side * (box.half_extents(k) + rng.uniform(0.05, 0.5));
    l0(j) = -box.half_extents(j) * rng.uniform(0.2, 0.9);
    l1(j) = box.half_extents(j) * rng.uniform(0.2, 0.9);
    const Eigen::Vector3d a0 = box.centre + box.rotation * l0;
    const Eigen::Vector3d a1 = box.centre + box.rotation * l1;
    const SignedDistance d = closest_points_segment_box(a0, a1, box);
    const Eigen::Vector3d outward = side * box.rotation.col(k);
    constexpr double step = 1e-6;
    const double central = (closest_points_segment_box(a0 + step * outward, a1, box).core_distance -
                            closest_points_segment_box(a0 - step * outward, a1, box).core_distance) /
                           (2.0 * step);
    EXPECT_NEAR(central, 0.5, 1e-6) << "case " << i;
    EXPECT_NEAR(-(1.0 - d.t_a) * d.normal.dot(outward), central, 1e-6) << "case " << i << " t " << d.t_a;
  }
}

TEST(CapsuleBox, TouchingAFaceGivesZeroDistance)
{
  RoundedBox box;
  box.half_extents = {0.5, 0.5, 0.5};
  box.radius = 0.25;
  const SignedDistance d = distance(Capsule{{-0.2, 0.0, 1.0}, {0.3, 0.0, 1.0}, 0.25}, box);
  EXPECT_EQ(d.distance, 0.0);
  EXPECT_TRUE(d.normal.isApprox(-Eigen::Vector3d::UnitZ()));
}

}  // namespace
}  // namespace pkc::collision
