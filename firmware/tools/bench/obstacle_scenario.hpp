#pragma once
// Scenario planar4-obstacle (shared/spec/scenarios.md), used by B2 and B4.

#include "control/collision/collision_world.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/collision_aware_objective.hpp"
#include "control/trajectory/straight_line.hpp"

#include <Eigen/Core>

namespace pkc::bench {

using ObstacleWorld = collision::CollisionWorld<1, 0>;
using ObstacleObjective = CollisionAwareObjective<4, 2, 4, ObstacleWorld>;

struct ObstacleScenario {
  Eigen::Vector4d q0{1.0, -0.6, -0.6, -0.6};
  double duration = 3.8;
  int node_count = 39;  // 38 intervals of 0.1 s
  StraightLineTrajectory<2> line;
  ObstacleWorld world;

  ObstacleScenario()
  {
    FrameKinematics<4> frames;
    forward_kinematics(models::planar4(), q0, frames);
    TaskPose start;
    start.position = frames.origin[5];
    line = StraightLineTrajectory<2>(start, Eigen::Vector3d(0.70, 0.75, 0.0), duration);
    (void)world.add(collision::Obstacle::of(collision::Sphere{Eigen::Vector3d(0.34, 0.59, 0.0), 0.08}));
  }

  // l = 20 l_CA + w_u l_u (d_a = 0.15 m).
  [[nodiscard]] ObstacleObjective objective(double control_weight) const
  {
    ObstacleObjective o;
    o.secondary.weights = ObjectiveWeights{0.0, 0.0, control_weight, 0.0, 0.3};
    o.collision_weight = 20.0;
    o.world = &world;
    return o;
  }

  // Smallest signed distance between any link capsule and the obstacle at configuration q.
  [[nodiscard]] double min_distance(const Eigen::Vector4d& q) const;
};

}  // namespace pkc::bench
