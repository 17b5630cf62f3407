#pragma once
// Exact closest points between a point or a segment and a box (the core of a rounded box).
//
// Point-box: outside, the clamped point; inside or on the surface, the nearest face (the first
// axis on ties), whose outward normal is then the witness direction, so the core distance is
// the box's signed distance function and never lacks a direction.
//
// Segment-box: minimises the box's signed distance f(t) along the segment. f is convex; between
// the breakpoints where a local coordinate crosses -h, 0 or +h it is either the root of a sum of
// squares of linear functions (outside) or the maximum of three linear functions (inside).
// The minimiser is therefore a breakpoint, the stationary point of one quadratic piece, or a
// crossing of two linear pieces; f is evaluated exactly at all of them. A segment parallel to
// the nearest face has a whole interval of minimisers; the witness is its middle, as for parallel
// segments, so that tilting the segment either way gives the mean of the two one-sided
// derivatives. When the segment pierces
// the box the result is the depth of its deepest point, which never exceeds the true
// penetration depth (the distance to translate the box off the whole segment). That point
// usually lies where two faces are equally deep (or on a mid-plane of the box); `normal` is then
// the distance's gradient (a weighted mix of the two face normals, shorter than 1, zero on a
// mid-plane), not a unit vector, so that the
// envelope-theorem gradient of distance_gradient.hpp stays exact.

#include "control/collision/shapes.hpp"
#include "control/collision/signed_distance.hpp"
#include "control/collision/witness_normal.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pkc::collision {

namespace detail {

// Signed distance of a point in box coordinates to the box |x_k| <= h_k.
inline double box_signed_distance(const Eigen::Vector3d& p_local, const Eigen::Vector3d& h)
{
  const Eigen::Vector3d excess = p_local.cwiseAbs() - h;
  return excess.cwiseMax(0.0).norm() + std::min(excess.maxCoeff(), 0.0);
}

}  // namespace detail

// A = the point p, B = the box core of `box` (its radius is ignored here).
inline SignedDistance closest_points_point_box(const Eigen::Vector3d& p, const RoundedBox& box)
{
  const Eigen::Vector3d& h = box.half_extents;
  const Eigen::Vector3d p_local = box.rotation.transpose() * (p - box.centre);
  SignedDistance r;
  r.point_a = p;
  const bool outside = (p_local.cwiseAbs() - h).maxCoeff() > 0.0;
  if (outside) {
    const Eigen::Vector3d q = p_local.cwiseMax(-h).cwiseMin(h);
    r.point_b = box.centre + box.rotation * q;
    // Outside means at least one coordinate is strictly beyond a face, so the witnesses differ
    // unless by round-off; the fallback is that face's inward normal.
    Eigen::Index k = 0;
    (p_local.cwiseAbs() - h).maxCoeff(&k);
    const Eigen::Vector3d inward = (p_local(k) >= 0.0 ? -1.0 : 1.0) * box.rotation.col(k);
    r.normal = witness_normal(r.point_a, r.point_b, inward, r.core_distance);
  } else {
    Eigen::Index k = 0;
    const double depth = (h - p_local.cwiseAbs()).minCoeff(&k);
    const double side = p_local(k) >= 0.0 ? 1.0 : -1.0;
    Eigen::Vector3d q = p_local;
    q(k) = side * h(k);
    r.point_b = box.centre + box.rotation * q;
    r.normal = -side * box.rotation.col(k);
    r.core_distance = -depth;
  }
  r.distance = r.core_distance;
  return r;
}

// A = the segment a0-a1, B = the box core of `box`.
inline SignedDistance closest_points_segment_box(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                                 const RoundedBox& box)
{
  const Eigen::Vector3d& h = box.half_extents;
  const Eigen::Vector3d p0 = box.rotation.transpose() * (a0 - box.centre);
  const Eigen::Vector3d d = box.rotation.transpose() * (a1 - a0);

  // Breakpoints: 0, 1 and where p_k(t) = p0_k + t d_k crosses -h_k, 0, +h_k inside (0, 1).
  double breaks[11];
  int break_count = 0;
  breaks[break_count++] = 0.0;
  breaks[break_count++] = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (d(k) == 0.0) {
      continue;
    }
    for (const double level : {-h(k), 0.0, h(k)}) {
      const double t = (level - p0(k)) / d(k);
      if (t > 0.0 && t < 1.0) {
        breaks[break_count++] = t;
      }
    }
  }
  for (int i = 1; i < break_count; ++i) {  // insertion sort: at most 11 values
    const double t = breaks[i];
    int j = i;
    for (; j > 0 && breaks[j - 1] > t; --j) {
      breaks[j] = breaks[j - 1];
    }
    breaks[j] = t;
  }

  // Every candidate is kept, so that a flat minimum (the segment parallel to the nearest face)
  // can be found as an interval afterwards: t = 0, then per piece (at most 10) its end, its
  // stationary point and three crossings.
  double candidate_t[1 + 5 * 10];
  double candidate_f[1 + 5 * 10];
  int candidate_count = 0;
  double best_f = detail::box_signed_distance(p0, h);
  candidate_t[candidate_count] = 0.0;
  candidate_f[candidate_count++] = best_f;
  const auto consider = [&](double t) {
    const double f = detail::box_signed_distance(p0 + t * d, h);
    candidate_t[candidate_count] = t;
    candidate_f[candidate_count++] = f;
    best_f = std::min(best_f, f);
  };
  for (int i = 1; i < break_count; ++i) {
    const double t0 = breaks[i - 1];
    const double t1 = breaks[i];
    consider(t1);
    if (!(t1 > t0)) {
      continue;
    }
    // On (t0, t1) the excess q_k(t) = |p_k(t)| - h_k = alpha_k + beta_k t is linear.
    const double mid = 0.5 * (t0 + t1);
    Eigen::Vector3d alpha;
    Eigen::Vector3d beta;
    double sum_ab = 0.0;
    double sum_bb = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double side = p0(k) + mid * d(k) >= 0.0 ? 1.0 : -1.0;
      alpha(k) = side * p0(k) - h(k);
      beta(k) = side * d(k);
      if (alpha(k) + beta(k) * mid > 0.0) {
        sum_ab += alpha(k) * beta(k);
        sum_bb += beta(k) * beta(k);
      }
    }
    if (sum_bb > 0.0) {
      consider(std::clamp(-sum_ab / sum_bb, t0, t1));
    }
    for (int i_k = 0; i_k < 3; ++i_k) {
      for (int j_k = i_k + 1; j_k < 3; ++j_k) {
        const double slope = beta(i_k) - beta(j_k);
        if (slope != 0.0) {
          const double t = (alpha(j_k) - alpha(i_k)) / slope;
          if (t > t0 && t < t1) {
            consider(t);
          }
        }
      }
    }
  }

  // f is convex, so its minimisers form an interval.
  const double round_off = 64.0 * std::numeric_limits<double>::epsilon() * (1.0 + p0.norm() + d.norm() + h.norm());
  double lo = 1.0;
  double hi = 0.0;
  for (int i = 0; i < candidate_count; ++i) {
    if (candidate_f[i] <= best_f + round_off) {
      lo = std::min(lo, candidate_t[i]);
      hi = std::max(hi, candidate_t[i]);
    }
  }
  const double best_t = 0.5 * (lo + hi);
  best_f = detail::box_signed_distance(p0 + best_t * d, h);

  SignedDistance r = closest_points_point_box(a0 + best_t * (a1 - a0), box);
  r.t_a = best_t;
  if (best_f < 0.0 && best_t > 0.0 && best_t < 1.0) {
    // The deepest point of a piercing segment lies where two of the six face depths
    // sigma p_k - h_k are equal (two faces, or both sides of one axis on its mid-plane); there the
    // distance's gradient is the multiplier-weighted mix of both, the one whose slope along the
    // segment vanishes, and it is shorter than a unit vector (zero on a mid-plane).
    const Eigen::Vector3d p = p0 + best_t * d;
    const double tolerance = 1e-12 * (1.0 + d.norm());
    for (int i = 0; i < 6; ++i) {
      const int k_i = i / 2;
      const double sigma_i = i % 2 == 0 ? 1.0 : -1.0;
      for (int j = i + 1; j < 6; ++j) {
        const int k_j = j / 2;
        const double sigma_j = j % 2 == 0 ? 1.0 : -1.0;
        const double beta_i = sigma_i * d(k_i);
        const double beta_j = sigma_j * d(k_j);
        const bool active = sigma_i * p(k_i) - h(k_i) >= best_f - tolerance &&
                            sigma_j * p(k_j) - h(k_j) >= best_f - tolerance;
        if (active && beta_i * beta_j < 0.0) {
          const double lambda_i = beta_j / (beta_j - beta_i);
          r.normal = -(lambda_i * sigma_i * box.rotation.col(k_i) + (1.0 - lambda_i) * sigma_j * box.rotation.col(k_j));
          return r;
        }
      }
    }
  }
  return r;
}

}  // namespace pkc::collision
