#include "firmware/tools/bench/obstacle_scenario.hpp"

#include "control/collision/distance_gradient.hpp"
#include "control/collision/distance_to_obstacle.hpp"

#include <limits>

namespace pkc::bench {

double ObstacleScenario::min_distance(const Eigen::Vector4d& q) const
{
  constexpr auto model = models::planar4();
  FrameKinematics<4> frames;
  forward_kinematics(model, q, frames);
  double d_min = std::numeric_limits<double>::infinity();
  for (const LinkCapsule& link : model.capsules) {
    const auto d = collision::distance(collision::link_capsule(frames, link), world.obstacle(0));
    d_min = std::min(d_min, d.distance);
  }
  return d_min;
}

}  // namespace pkc::bench
