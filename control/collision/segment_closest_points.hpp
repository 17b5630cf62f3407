#pragma once
// Exact closest points between points and segments (the cores of spheres and capsules).
//
// Segment-segment minimises |A(s) - B(t)|^2 over the unit square, a convex quadratic: if the
// minimiser of the two infinite lines lies inside the square it is the answer; otherwise the
// minimum lies on the square's boundary, i.e. one witness is an endpoint, and the best of the
// four endpoint-to-segment projections is exact. Degenerate inputs:
// - a segment shorter than kPointLength is treated as its first endpoint;
// - parallel segments (sin^2 of the angle below kParallelSin2) have a whole interval of closest
//   pairs; the witness is the middle of the overlap of their projections when that is a
//   minimiser (so rotating either way gives the mean of the two one-sided derivatives);
// - coincident witnesses take the normal perpendicular to both segments (d_a x d_b), or to the
//   one segment when they are parallel, or +x for two points (witness_normal.hpp).

#include "control/collision/signed_distance.hpp"
#include "control/collision/witness_normal.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pkc::collision {

inline constexpr double kPointLength = 1e-12;   // [m]
inline constexpr double kParallelSin2 = 1e-12;  // sin^2 of the angle between the segments

namespace detail {

inline double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

// Fills the witnesses and the core distance of a pair found by parameters (s on A, t on B).
inline SignedDistance segment_pair(const Eigen::Vector3d& a0, const Eigen::Vector3d& d_a, double s,
                                   const Eigen::Vector3d& b0, const Eigen::Vector3d& d_b, double t,
                                   const Eigen::Vector3d& fallback_normal)
{
  SignedDistance r;
  r.t_a = s;
  r.t_b = t;
  r.point_a = a0 + s * d_a;
  r.point_b = b0 + t * d_b;
  r.normal = witness_normal(r.point_a, r.point_b, fallback_normal, r.core_distance);
  r.distance = r.core_distance;
  return r;
}

}  // namespace detail

// Closest point of segment b0-b1 to point p; point_a = p (t_a = 0), point_b on the segment.
inline SignedDistance closest_points_point_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& b0,
                                                   const Eigen::Vector3d& b1)
{
  const Eigen::Vector3d d_b = b1 - b0;
  const double e = d_b.squaredNorm();
  if (e <= kPointLength * kPointLength) {
    return detail::segment_pair(p, Eigen::Vector3d::Zero(), 0.0, b0, d_b, 0.0, Eigen::Vector3d::UnitX());
  }
  const double t = detail::clamp01(d_b.dot(p - b0) / e);
  return detail::segment_pair(p, Eigen::Vector3d::Zero(), 0.0, b0, d_b, t, -perpendicular_to(d_b));
}

// Closest points of segments a0-a1 and b0-b1.
inline SignedDistance closest_points_segment_segment(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                                     const Eigen::Vector3d& b0, const Eigen::Vector3d& b1)
{
  const Eigen::Vector3d d_a = a1 - a0;
  const Eigen::Vector3d d_b = b1 - b0;
  const Eigen::Vector3d r = a0 - b0;
  const double a = d_a.squaredNorm();
  const double e = d_b.squaredNorm();
  constexpr double point_sq = kPointLength * kPointLength;
  if (a <= point_sq) {
    return closest_points_point_segment(a0, b0, b1);
  }
  if (e <= point_sq) {
    return swapped(closest_points_point_segment(b0, a0, a1));
  }
  const double b = d_a.dot(d_b);
  const double c = d_a.dot(r);
  const double f = d_b.dot(r);
  const double denom = a * e - b * b;  // |d_a|^2 |d_b|^2 sin^2(angle)
  const bool parallel = denom <= kParallelSin2 * a * e;
  const Eigen::Vector3d fallback = parallel ? perpendicular_to(d_a) : d_a.cross(d_b).normalized();

  // Interior minimiser of the two lines; t is the projection of A(s) on B's line. Near-parallel
  // lines make s ill-conditioned, but the pair stays a valid one, so it competes below.
  double interior_s = -1.0;
  double interior_t = -1.0;
  if (denom > 0.0) {
    interior_s = (b * f - c * e) / denom;
    interior_t = (b * interior_s + f) / e;
  }
  const bool interior_valid = interior_s >= 0.0 && interior_s <= 1.0 && interior_t >= 0.0 && interior_t <= 1.0;
  if (interior_valid && !parallel) {
    return detail::segment_pair(a0, d_a, interior_s, b0, d_b, interior_t, fallback);
  }

  // Boundary of the parameter square: one witness is an endpoint.
  const double candidates[5][2] = {
      {0.0, detail::clamp01(f / e)},
      {1.0, detail::clamp01((b + f) / e)},
      {detail::clamp01(-c / a), 0.0},
      {detail::clamp01((b - c) / a), 1.0},
      {interior_s, interior_t},
  };
  const int candidate_count = interior_valid ? 5 : 4;
  double best_sq = std::numeric_limits<double>::infinity();
  double best_s = 0.0;
  double best_t = 0.0;
  for (int i = 0; i < candidate_count; ++i) {
    const double sq = (a0 + candidates[i][0] * d_a - b0 - candidates[i][1] * d_b).squaredNorm();
    if (sq < best_sq) {
      best_sq = sq;
      best_s = candidates[i][0];
      best_t = candidates[i][1];
    }
  }
  if (parallel) {
    // Middle of the overlap of B's projection on A, kept when it is a minimiser to round-off.
    const double lo = std::max(0.0, std::min(-c / a, (b - c) / a));
    const double hi = std::min(1.0, std::max(-c / a, (b - c) / a));
    if (lo <= hi) {
      const double s = 0.5 * (lo + hi);
      const double t = detail::clamp01((b * s + f) / e);
      const double sq = (a0 + s * d_a - b0 - t * d_b).squaredNorm();
      const double round_off = 64.0 * std::numeric_limits<double>::epsilon() * (a + e + r.squaredNorm());
      if (sq <= best_sq + round_off) {
        best_s = s;
        best_t = t;
      }
    }
  }
  return detail::segment_pair(a0, d_a, best_s, b0, d_b, best_t, fallback);
}

}  // namespace pkc::collision
