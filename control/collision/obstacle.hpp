#pragma once
// An obstacle: one swept-sphere volume moving at a constant, known velocity, so the MPC can
// predict where it will be at every node of its horizon. Static obstacles have zero velocity.

#include "control/collision/shapes.hpp"

#include <Eigen/Core>

namespace pkc::collision {

enum class ObstacleShape { sphere, capsule, rounded_box };

struct Obstacle {
  ObstacleShape shape = ObstacleShape::sphere;
  Sphere sphere{};       // used when shape == sphere
  Capsule capsule{};     // used when shape == capsule
  RoundedBox box{};      // used when shape == rounded_box
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // [m/s], world frame

  static Obstacle of(const Sphere& s, const Eigen::Vector3d& v = Eigen::Vector3d::Zero())
  {
    Obstacle o;
    o.shape = ObstacleShape::sphere;
    o.sphere = s;
    o.velocity = v;
    return o;
  }
  static Obstacle of(const Capsule& c, const Eigen::Vector3d& v = Eigen::Vector3d::Zero())
  {
    Obstacle o;
    o.shape = ObstacleShape::capsule;
    o.capsule = c;
    o.velocity = v;
    return o;
  }
  static Obstacle of(const RoundedBox& b, const Eigen::Vector3d& v = Eigen::Vector3d::Zero())
  {
    Obstacle o;
    o.shape = ObstacleShape::rounded_box;
    o.box = b;
    o.velocity = v;
    return o;
  }

  // The obstacle at time `time` [s] after the world's reference instant: shifted by velocity * time.
  [[nodiscard]] Obstacle at(double time) const
  {
    Obstacle o = *this;
    const Eigen::Vector3d shift = velocity * time;
    o.sphere.centre += shift;
    o.capsule.a += shift;
    o.capsule.b += shift;
    o.box.centre += shift;
    return o;
  }
};

}  // namespace pkc::collision
