// The planar4-obstacle scenario of shared/spec/scenarios.md (benchmarks B2, B4) at its start.

#include "control/objectives/collision_avoidance.hpp"
#include "control/models/planar4.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>

namespace pkc {
namespace {

// Scenario: q0 = [1.0, -0.6, -0.6, -0.6], circle centre (0.34, 0.59) radius 0.08.
// Reference distances from an independent 2-D computation (joint points from the cumulative
// angles 1.0, 0.4, -0.2, -0.8 and link lengths 0.40, 0.35, 0.30, 0.25; point-to-segment
// projection in the plane; minus 0.08 + 0.04), done in Python outside this code base.
constexpr std::array<double, 4> kDistanceAtStart{0.1620699699977628, 0.06516676071874683, 0.110467238893274,
                                                  0.40325600773460957};

struct Planar4Obstacle : ::testing::Test {
  static constexpr auto model = models::planar4();
  Eigen::Matrix<double, 4, 1> q0{1.0, -0.6, -0.6, -0.6};
  collision::Sphere obstacle{{0.34, 0.59, 0.0}, 0.08};
  FrameKinematics<4> frames;

  void SetUp() override { forward_kinematics(model, q0, frames); }
};

TEST_F(Planar4Obstacle, LinkDistancesAtTheStartMatchThePlanarReference)
{
  for (std::size_t i = 0; i < 4; ++i) {
    const collision::SignedDistance d =
        collision::distance(collision::link_capsule(frames, model.capsules[i]), obstacle);
    EXPECT_NEAR(d.distance, kDistanceAtStart[i], 1e-12) << "link " << i + 1;
    EXPECT_NEAR(d.normal.z(), 0.0, 1e-15);  // stays in the plane
  }
}

TEST_F(Planar4Obstacle, CostAtTheStartSumsTheTwoLinksInsideTheActivationDistance)
{
  collision::CollisionWorld<1, 0> world;
  ASSERT_EQ(world.add(collision::Obstacle::of(obstacle)), collision::WorldStatus::ok);
  // Links 2 (0.065 m) and 3 (0.110 m) are within d_a = 0.15 m; links 1 and 4 are not.
  const double expected = (0.15 - kDistanceAtStart[1]) * (0.15 - kDistanceAtStart[1]) * (0.15 - kDistanceAtStart[1]) +
                          (0.15 - kDistanceAtStart[2]) * (0.15 - kDistanceAtStart[2]) * (0.15 - kDistanceAtStart[2]);
  EXPECT_NEAR(collision_avoidance_cost(model, frames, world, 0.0, CollisionAvoidanceSettings{}, nullptr), expected, 1e-14);
}

}  // namespace
}  // namespace pkc
