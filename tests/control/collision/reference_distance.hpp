#pragma once
// Independent brute-force references for the swept-sphere distances, sharing no code with
// control/collision: dense sampling (error bounded by the Lipschitz constant times half the
// sample spacing) and golden-section minimisation of the convex distance along each segment
// (converged to round-off, for the 1e-9 agreement checks).

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pkc::collision::test {

// Minimum of a convex function on [0, 1] by golden-section search (interval below 1e-15).
template <typename F>
double golden_minimum(F&& f)
{
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double lo = 0.0;
  double hi = 1.0;
  double x1 = hi - inv_phi * (hi - lo);
  double x2 = lo + inv_phi * (hi - lo);
  double f1 = f(x1);
  double f2 = f(x2);
  for (int i = 0; i < 80; ++i) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - inv_phi * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + inv_phi * (hi - lo);
      f2 = f(x2);
    }
  }
  return std::min({f(0.0), f(1.0), f1, f2});
}

inline Eigen::Vector3d lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double t)
{
  return a + t * (b - a);
}

inline double golden_point_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  return golden_minimum([&](double t) { return (p - lerp(a, b, t)).norm(); });
}

inline double golden_segment_segment(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b0,
                                     const Eigen::Vector3d& b1)
{
  return golden_minimum([&](double s) { return golden_point_segment(lerp(a0, a1, s), b0, b1); });
}

// Minimum over (n + 1)^2 sample pairs; exceeds the true distance by at most (|A| + |B|) / (2 n).
inline double sampled_segment_segment(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b0,
                                      const Eigen::Vector3d& b1, int n)
{
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p = lerp(a0, a1, static_cast<double>(i) / n);
    for (int j = 0; j <= n; ++j) {
      best = std::min(best, (p - lerp(b0, b1, static_cast<double>(j) / n)).norm());
    }
  }
  return best;
}

// A box given by centre, axes (columns) and half extents, as the references see it.
struct ReferenceBox {
  Eigen::Vector3d centre;
  Eigen::Matrix3d axes;
  Eigen::Vector3d half;

  [[nodiscard]] Eigen::Vector3d point(double u, double v, double w) const  // u, v, w in [-1, 1]
  {
    return centre + axes * Eigen::Vector3d(u * half.x(), v * half.y(), w * half.z());
  }
};

inline bool inside(const ReferenceBox& box, const Eigen::Vector3d& p)
{
  const Eigen::Vector3d local = box.axes.transpose() * (p - box.centre);
  return (local.cwiseAbs().array() <= box.half.array()).all();
}

// Signed distance of p to the box from samples of the box surface on an n x n grid per face:
// positive outside, negative inside; the magnitude exceeds the truth by at most the half
// diagonal of a grid cell.
inline double sampled_point_box(const ReferenceBox& box, const Eigen::Vector3d& p, int n)
{
  double best = std::numeric_limits<double>::infinity();
  for (int face = 0; face < 3; ++face) {
    for (const double side : {-1.0, 1.0}) {
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          const double u = -1.0 + 2.0 * i / n;
          const double v = -1.0 + 2.0 * j / n;
          const Eigen::Vector3d q = face == 0 ? box.point(side, u, v) : face == 1 ? box.point(u, side, v)
                                                                                 : box.point(u, v, side);
          best = std::min(best, (p - q).norm());
        }
      }
    }
  }
  return inside(box, p) ? -best : best;
}

// Signed distance of p to the box by the textbook closed form, written independently: clamp
// outside, nearest face inside.
inline double exact_point_box(const ReferenceBox& box, const Eigen::Vector3d& p)
{
  const Eigen::Vector3d local = box.axes.transpose() * (p - box.centre);
  if (inside(box, p)) {
    double depth = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      depth = std::min(depth, box.half(k) - std::abs(local(k)));
    }
    return -depth;
  }
  Eigen::Vector3d clamped;
  for (int k = 0; k < 3; ++k) {
    clamped(k) = std::clamp(local(k), -box.half(k), box.half(k));
  }
  return (local - clamped).norm();
}

inline double golden_segment_box(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const ReferenceBox& box)
{
  return golden_minimum([&](double t) { return exact_point_box(box, lerp(a0, a1, t)); });
}

// Minimum of the sampled point-box distance over n + 1 points of the segment.
inline double sampled_segment_box(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const ReferenceBox& box,
                                  int n_segment, int n_face)
{
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n_segment; ++i) {
    best = std::min(best, sampled_point_box(box, lerp(a0, a1, static_cast<double>(i) / n_segment), n_face));
  }
  return best;
}

}  // namespace pkc::collision::test
