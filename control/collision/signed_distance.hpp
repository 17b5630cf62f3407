#pragma once
// Result of every distance query: signed distance of two swept-sphere volumes A and B and the
// witnesses on their cores.
//
// Invariants (tests check them): point_b - point_a == core_distance * normal, |normal| == 1,
// distance == core_distance - radius_a - radius_b; the one exception is a segment whose
// deepest point inside a box core lies between two faces (box_closest_points.hpp), where
// `normal` is the distance gradient and shorter than 1. The surface witnesses are
// point_a + radius_a * normal and point_b - radius_b * normal.
// `normal` is the gradient of the distance with respect to translating B, -normal with respect
// to translating A.

#include <Eigen/Core>

namespace pkc::collision {

struct SignedDistance {
  double distance = 0.0;       // negative when the volumes overlap
  double core_distance = 0.0;  // signed distance of the cores (negative only inside a box core)
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  // witness on A's core
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();  // witness on B's core
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // unit, from A towards B
  double t_a = 0.0;  // witness parameter on A's segment: point_a = (1 - t_a) a + t_a b
  double t_b = 0.0;  // the same on B's segment (0 for spheres and boxes)
};

// The same pair seen from B: witnesses swapped, normal reversed.
inline SignedDistance swapped(const SignedDistance& r)
{
  SignedDistance s = r;
  s.point_a = r.point_b;
  s.point_b = r.point_a;
  s.normal = -r.normal;
  s.t_a = r.t_b;
  s.t_b = r.t_a;
  return s;
}

}  // namespace pkc::collision
