// Properties every distance must have: symmetry in its arguments and invariance under rigid
// motions of the pair (the witnesses move with it).

#include "control/collision/distance.hpp"
#include "tests/control/collision/random_shapes.hpp"
#include "tests/control/collision/reference_distance.hpp"

#include <gtest/gtest.h>

namespace pkc::collision {
namespace {

using test::SegmentCase;
using test::ShapeSampler;

// Coordinates are O(1), rotating them costs a few ulps per operation; 1e-12 leaves room for the
// ill-conditioned near-parallel pairs while failing any real asymmetry.
constexpr double kRoundOff = 1e-12;

struct RigidMotion {
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  [[nodiscard]] Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return R * x + p; }
  [[nodiscard]] Capsule operator()(const Capsule& c) const { return {(*this)(c.a), (*this)(c.b), c.radius}; }
  [[nodiscard]] RoundedBox operator()(const RoundedBox& b) const
  {
    RoundedBox m = b;
    m.centre = (*this)(b.centre);
    m.rotation = R * b.rotation;
    return m;
  }
};

TEST(CapsuleCapsule, DistanceIsSymmetricAndWitnessesSwap)
{
  ShapeSampler rng(21);
  for (int c = 0; c < static_cast<int>(SegmentCase::count); ++c) {
    for (int i = 0; i < 500; ++i) {
      const test::SegmentPair s = rng.segments(static_cast<SegmentCase>(c));
      const Capsule a{s.a0, s.a1, 0.1};
      const Capsule b{s.b0, s.b1, 0.05};
      const SignedDistance ab = distance(a, b);
      const SignedDistance ba = distance(b, a);
      ASSERT_NEAR(ab.distance, ba.distance, kRoundOff) << "case " << c << " pair " << i;
      if (ab.core_distance > 1e-6 && c != static_cast<int>(SegmentCase::parallel) &&
          c != static_cast<int>(SegmentCase::near_parallel)) {
        // Unique witnesses: the same points, the normal reversed.
        EXPECT_NEAR((ab.point_a - ba.point_b).norm(), 0.0, 1e-9) << "case " << c << " pair " << i;
        EXPECT_NEAR((ab.normal + ba.normal).norm(), 0.0, 1e-9);
      }
    }
  }
}

// Against an independent reference (golden-section search along the capsule's axis), from either
// side: the sphere-capsule distance is the capsule's, with the witnesses and the normal swapped.
TEST(SphereCapsule, MatchesTheGoldenSectionDistanceFromEitherSide)
{
  ShapeSampler rng(22);
  for (int i = 0; i < 1000; ++i) {
    const Sphere s{rng.point(), 0.1};
    const Capsule c{rng.point(), rng.point(), 0.2};
    const double reference = test::golden_point_segment(s.centre, c.a, c.b) - 0.1 - 0.2;
    const SignedDistance sc = distance(s, c);
    const SignedDistance cs = distance(c, s);
    EXPECT_NEAR(sc.distance, reference, 1e-9) << "pair " << i;
    EXPECT_NEAR(cs.distance, reference, 1e-9) << "pair " << i;
    EXPECT_EQ(sc.point_a, s.centre) << "the sphere's core is its centre";
    EXPECT_EQ(cs.point_b, s.centre);
    EXPECT_NEAR(test::golden_point_segment(sc.point_b, c.a, c.b), 0.0, 1e-9) << "the witness lies on the axis";
    EXPECT_NEAR((sc.point_b - sc.point_a).dot(sc.normal), sc.distance + 0.3, 1e-9) << "the normal points from a to b";
    EXPECT_NEAR((cs.point_b - cs.point_a).dot(cs.normal), cs.distance + 0.3, 1e-9);
  }
}

TEST(CapsuleCapsule, IsInvariantUnderRigidMotion)
{
  ShapeSampler rng(23);
  for (int c = 0; c < static_cast<int>(SegmentCase::count); ++c) {
    for (int i = 0; i < 500; ++i) {
      const test::SegmentPair s = rng.segments(static_cast<SegmentCase>(c));
      const Capsule a{s.a0, s.a1, 0.1};
      const Capsule b{s.b0, s.b1, 0.05};
      const RigidMotion m{rng.rotation(), rng.point(2.0)};
      const SignedDistance d = distance(a, b);
      const SignedDistance moved = distance(m(a), m(b));
      ASSERT_NEAR(d.distance, moved.distance, kRoundOff) << "case " << c << " pair " << i;
      if (d.core_distance > 1e-6 && c != static_cast<int>(SegmentCase::parallel) &&
          c != static_cast<int>(SegmentCase::near_parallel)) {
        EXPECT_NEAR((m(d.point_a) - moved.point_a).norm(), 0.0, 1e-9) << "case " << c << " pair " << i;
        EXPECT_NEAR((m.R * d.normal - moved.normal).norm(), 0.0, 1e-9);
      }
    }
  }
}

TEST(CapsuleBox, IsInvariantUnderRigidMotion)
{
  ShapeSampler rng(24);
  for (int i = 0; i < 2000; ++i) {
    RoundedBox box;
    box.centre = rng.point(0.5);
    box.rotation = rng.rotation();
    box.half_extents = Eigen::Vector3d(rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.5));
    box.radius = 0.05;
    const Capsule c{rng.point(), rng.point(), 0.1};
    const RigidMotion m{rng.rotation(), rng.point(2.0)};
    ASSERT_NEAR(distance(c, box).distance, distance(m(c), m(box)).distance, kRoundOff) << "pair " << i;
  }
}

TEST(SphereSphere, IsInvariantUnderRigidMotion)
{
  ShapeSampler rng(25);
  for (int i = 0; i < 1000; ++i) {
    const Sphere a{rng.point(), 0.1};
    const Sphere b{rng.point(), 0.2};
    const RigidMotion m{rng.rotation(), rng.point(2.0)};
    EXPECT_NEAR(distance(a, b).distance, distance(Sphere{m(a.centre), 0.1}, Sphere{m(b.centre), 0.2}).distance,
                kRoundOff);
  }
}

}  // namespace
}  // namespace pkc::collision
