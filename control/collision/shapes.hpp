#pragma once
// Swept-sphere volumes: a core (point, segment or box) grown by a radius. Every distance in
// control/collision is computed between the cores and then reduced by the two radii.

#include <Eigen/Core>

namespace pkc::collision {

// All points within `radius` of `centre`.
struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// All points within `radius` of the segment a-b; a == b is a sphere.
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// All points within `radius` of the box centre + rotation * x, |x_k| <= half_extents_k.
// A zero half extent gives a rectangle-swept sphere; radius 0 a sharp box.
struct RoundedBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // box axes in the world, orthonormal
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // each >= 0
  double radius = 0.0;
};

}  // namespace pkc::collision
