#pragma once
// Seed eq. (26): l_CA = sum_{i,j} (d_a - d_ij(q))^3 over link capsules i and obstacles j with
// d_ij < d_a, plus optionally the same over self-collision capsule pairs with their own
// activation distance. Twice continuously differentiable in d at d = d_a; its gradient is
// dl/dq = -3 sum (d_a - d_ij)^2 dd_ij/dq (control/collision/distance_gradient.hpp).

#include "control/collision/collision_world.hpp"
#include "control/collision/distance_gradient.hpp"
#include "control/collision/distance_to_obstacle.hpp"
#include "control/kinematics/forward_kinematics.hpp"
#include "control/robot_model.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <type_traits>

namespace pkc {

struct CollisionAvoidanceSettings {
  double activation_distance = 0.15;       // d_a for link-obstacle pairs [m]
  bool self_collision = false;             // also sum over the world's self-collision pairs
  double self_activation_distance = 0.05;  // d_a for self pairs [m]
};

// l_CA at the configuration whose frames are given, with the obstacles predicted at `time` [s];
// writes dl/dq into *gradient when it is not null (not deduced, so nullptr works).
template <int N, int M, int C, int K, int S>
double collision_avoidance_cost(const RobotModel<N, M, C>& model, const FrameKinematics<N>& frames,
                                const collision::CollisionWorld<K, S>& world, double time,
                                const CollisionAvoidanceSettings& settings,
                                std::type_identity_t<Eigen::Matrix<double, N, 1>>* gradient)
{
  double l = 0.0;
  if (gradient != nullptr) {
    gradient->setZero();
  }
  for (int j = 0; j < world.obstacle_count(); ++j) {
    const collision::Obstacle obstacle = world.obstacle(j).at(time);
    for (const LinkCapsule& link : model.capsules) {
      const collision::SignedDistance d = collision::distance(collision::link_capsule(frames, link), obstacle);
      const double gap = settings.activation_distance - d.distance;
      if (gap <= 0.0) {
        continue;
      }
      l += gap * gap * gap;
      if (gradient != nullptr) {
        *gradient -= 3.0 * gap * gap * collision::link_obstacle_distance_gradient(frames, link, d);
      }
    }
  }
  if (!settings.self_collision) {
    return l;
  }
  for (int p = 0; p < world.self_pair_count(); ++p) {
    const LinkCapsule& link_a = model.capsules[static_cast<std::size_t>(world.self_pair(p).first)];
    const LinkCapsule& link_b = model.capsules[static_cast<std::size_t>(world.self_pair(p).second)];
    const collision::SignedDistance d =
        collision::distance(collision::link_capsule(frames, link_a), collision::link_capsule(frames, link_b));
    const double gap = settings.self_activation_distance - d.distance;
    if (gap <= 0.0) {
      continue;
    }
    l += gap * gap * gap;
    if (gradient != nullptr) {
      *gradient -= 3.0 * gap * gap * collision::link_link_distance_gradient(frames, link_a, link_b, d);
    }
  }
  return l;
}

}  // namespace pkc
