#pragma once
// The unit normal between two core witnesses, with a defined direction when they coincide.
//
// Below kCoincidentDistance the difference of the witnesses carries no direction (it is
// round-off), and the distance is not differentiable there: the caller supplies the direction it
// prefers (perpendicular to both segments, to the one segment, or +x for two points) and gets
// a deterministic result.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace pkc::collision {

inline constexpr double kCoincidentDistance = 1e-12;  // [m]

// A unit vector perpendicular to v (v != 0): v crossed with the world axis least aligned with it.
inline Eigen::Vector3d perpendicular_to(const Eigen::Vector3d& v)
{
  const Eigen::Vector3d m = v.cwiseAbs();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  if (m.y() < m.x() && m.y() <= m.z()) {
    axis = Eigen::Vector3d::UnitY();
  } else if (m.z() < m.x() && m.z() < m.y()) {
    axis = Eigen::Vector3d::UnitZ();
  }
  return v.cross(axis).normalized();
}

// (to - from) / |to - from|, or `fallback` (unit) when the points coincide; writes the distance.
inline Eigen::Vector3d witness_normal(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                      const Eigen::Vector3d& fallback, double& distance)
{
  const Eigen::Vector3d delta = to - from;
  distance = delta.norm();
  if (distance <= kCoincidentDistance) {
    return fallback;
  }
  return delta / distance;
}

}  // namespace pkc::collision
