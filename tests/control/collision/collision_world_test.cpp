// The fixed-capacity collision world and obstacle prediction; the Panda's self-collision pairs.

#include "control/collision/collision_world.hpp"
#include "control/collision/distance.hpp"
#include "control/collision/distance_gradient.hpp"
#include "control/collision/self_collision_pairs.hpp"
#include "control/models/panda.hpp"

#include <gtest/gtest.h>

#include <cstddef>

namespace pkc::collision {
namespace {

TEST(CollisionWorld, RejectsObstaclesBeyondItsCapacity)
{
  CollisionWorld<2, 1> world;
  EXPECT_EQ(world.add(Obstacle::of(Sphere{{0.0, 0.0, 0.0}, 0.1})), WorldStatus::ok);
  EXPECT_EQ(world.add(Obstacle::of(Sphere{{1.0, 0.0, 0.0}, 0.1})), WorldStatus::ok);
  EXPECT_EQ(world.add(Obstacle::of(Sphere{{2.0, 0.0, 0.0}, 0.1})), WorldStatus::full);
  EXPECT_EQ(world.obstacle_count(), 2);
  EXPECT_EQ(world.obstacle(1).sphere.centre.x(), 1.0);
  EXPECT_EQ(world.add_self_pair({0, 3}), WorldStatus::ok);
  EXPECT_EQ(world.add_self_pair({0, 4}), WorldStatus::full);
  world.clear();
  EXPECT_EQ(world.obstacle_count(), 0);
  EXPECT_EQ(world.self_pair_count(), 0);
}

TEST(Obstacle, MovesAlongItsVelocityOverTheHorizon)
{
  RoundedBox box;
  box.centre = {0.5, 0.0, 0.2};
  box.half_extents = {0.1, 0.2, 0.3};
  const Eigen::Vector3d v(0.1, -0.2, 0.0);
  const Obstacle o = Obstacle::of(box, v).at(1.5);
  EXPECT_TRUE(o.box.centre.isApprox(Eigen::Vector3d(0.65, -0.3, 0.2)));
  EXPECT_EQ(o.box.half_extents, box.half_extents);
  const Obstacle c = Obstacle::of(Capsule{{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 0.1}, v).at(2.0);
  EXPECT_TRUE(c.capsule.a.isApprox(Eigen::Vector3d(0.2, -0.4, 0.0)));
  EXPECT_TRUE(c.capsule.b.isApprox(Eigen::Vector3d(0.2, -0.4, 1.0)));
  const Obstacle s = Obstacle::of(Sphere{{0.3, 0.2, 0.1}, 0.05}, v).at(0.5);
  EXPECT_TRUE(s.sphere.centre.isApprox(Eigen::Vector3d(0.35, 0.1, 0.1)));
  EXPECT_EQ(s.sphere.radius, 0.05);
}

TEST(Obstacle, StaticObstacleStaysPut)
{
  const Obstacle o = Obstacle::of(Sphere{{0.3, 0.2, 0.1}, 0.05}).at(10.0);
  EXPECT_EQ(o.sphere.centre, Eigen::Vector3d(0.3, 0.2, 0.1));
}

TEST(PandaSelfCollisionPairs, ShareNoFrameOrigin)
{
  constexpr auto model = models::panda();
  for (const CapsulePair& p : panda_self_collision_pairs) {
    const LinkCapsule& a = model.capsules[static_cast<std::size_t>(p.first)];
    const LinkCapsule& b = model.capsules[static_cast<std::size_t>(p.second)];
    EXPECT_NE(a.to_frame, b.from_frame) << p.first << "-" << p.second;
    EXPECT_NE(a.from_frame, b.to_frame) << p.first << "-" << p.second;
    EXPECT_GE(p.second - p.first, 2);
  }
}

TEST(PandaSelfCollisionPairs, AreClearOfEachOtherAtTheComfortPose)
{
  constexpr auto model = models::panda();
  Eigen::Matrix<double, 7, 1> q;
  for (int i = 0; i < 7; ++i) {
    q(i) = model.q_comfort[static_cast<std::size_t>(i)];
  }
  FrameKinematics<7> frames;
  forward_kinematics(model, q, frames);
  for (const CapsulePair& p : panda_self_collision_pairs) {
    const SignedDistance d = distance(link_capsule(frames, model.capsules[static_cast<std::size_t>(p.first)]),
                                      link_capsule(frames, model.capsules[static_cast<std::size_t>(p.second)]));
    // Clear by more than the default self-collision activation distance (0.05 m).
    EXPECT_GT(d.distance, 0.1) << p.first << "-" << p.second;
  }
}

}  // namespace
}  // namespace pkc::collision
