#pragma once
// Signed distance between two swept-sphere volumes: the distance of their cores minus both radii
// (negative when they overlap). Exact whenever the cores are disjoint; when the cores themselves
// meet (crossing segments, a segment through a box) see segment_closest_points.hpp and
// box_closest_points.hpp for what is reported. The robot's links are capsules, so every pair
// with a capsule has it first: a robot witness is then always point_a at parameter t_a.

#include "control/collision/box_closest_points.hpp"
#include "control/collision/segment_closest_points.hpp"
#include "control/collision/shapes.hpp"
#include "control/collision/signed_distance.hpp"

namespace pkc::collision {

namespace detail {

inline SignedDistance with_radii(SignedDistance r, double radius_a, double radius_b)
{
  r.distance = r.core_distance - radius_a - radius_b;
  return r;
}

}  // namespace detail

inline SignedDistance distance(const Sphere& a, const Sphere& b)
{
  SignedDistance r;
  r.point_a = a.centre;
  r.point_b = b.centre;
  r.normal = witness_normal(a.centre, b.centre, Eigen::Vector3d::UnitX(), r.core_distance);
  return detail::with_radii(r, a.radius, b.radius);
}

inline SignedDistance distance(const Sphere& a, const Capsule& b)
{
  return detail::with_radii(closest_points_point_segment(a.centre, b.a, b.b), a.radius, b.radius);
}

inline SignedDistance distance(const Capsule& a, const Sphere& b) { return swapped(distance(b, a)); }

inline SignedDistance distance(const Capsule& a, const Capsule& b)
{
  return detail::with_radii(closest_points_segment_segment(a.a, a.b, b.a, b.b), a.radius, b.radius);
}

inline SignedDistance distance(const Sphere& a, const RoundedBox& b)
{
  return detail::with_radii(closest_points_point_box(a.centre, b), a.radius, b.radius);
}

inline SignedDistance distance(const Capsule& a, const RoundedBox& b)
{
  return detail::with_radii(closest_points_segment_box(a.a, a.b, b), a.radius, b.radius);
}

}  // namespace pkc::collision
