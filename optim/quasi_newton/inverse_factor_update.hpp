#pragma once
// The BFGS update carried out on a factor Z of the inverse Hessian, Z Z^T = B^{-1}, in O(n^2):
// Powell (1987), "Updating conjugate directions by the BFGS formula", Math. Programming
// 38:29-46. The columns of Z are conjugate directions of B (Z^T B Z = I). With Z' = Z Q, Q
// orthogonal such that Z'^T B s = sigma e_1, every column of Z' but the first is B-orthogonal
// to s, so B+ = B - B s s^T B / s^T B s + r r^T / s^T r keeps them conjugate once their
// component along s is removed; the first column becomes s / sqrt(s^T r):
//   z+_1 = s / sqrt(s^T r),   z+_j = z'_j - (r^T z'_j / s^T r) s   (j >= 2).
// Then Z+ Z+^T r = s exactly (the secant condition) whatever the rounding in Z. Any factor
// Z = L^{-T} Q of B^{-1} serves the dual active-set QP, so Z need never be triangular. With
// s^T B s > 0 the new Z is nonsingular even when Bs is off B s by rounding: s is not in the span
// of the other columns. So Z can be the only copy of the model.

#include "optim/linalg/dot.hpp"
#include "optim/types.hpp"

#include <algorithm>
#include <cmath>

namespace pkc::optim {

struct InverseFactorUpdate {
  bool applied = false;  // false: s^T r or Bs unusable, or Bs too far from the model's B s; Z unchanged
  // |Z Z^T Bs - s| / |s| (infinity norms): how far Bs is from B s of the model Z stands for,
  // along the step. Zero in exact arithmetic when Bs = (Z Z^T)^{-1} s.
  double mismatch = 0.0;
};

// Workspace of inverse_factor_update; sized by n, owned by the caller.
template <int n>
struct InverseFactorWorkspace {
  Vector<n> w;  // Z^T B s, then the Householder vector
  Vector<n> p;  // Z^T r
  Vector<n> u;  // Z v
};

// Applies the update of the header comment for the step s, the (possibly damped) gradient change
// r with s^T r > 0, and Bs = B s of the matrix B = (Z Z^T)^{-1} before the update, unless the
// mismatch exceeds max_mismatch. Q is one Householder reflection: two passes read Z (Z^T Bs and
// Z^T r, then Z v) and one updates it, about 5 n^2 multiply-adds; the mismatch costs O(n), as
// Z Z^T Bs = Z w = Z v + sigma z_1.
template <int n>
InverseFactorUpdate inverse_factor_update(Matrix<n, n>& Z, const Vector<n>& s, const Vector<n>& r,
                                          const Vector<n>& Bs, double max_mismatch, InverseFactorWorkspace<n>& ws)
{
  InverseFactorUpdate result;
  const double sr = s.dot(r);
  if (!(sr > 0.0)) {
    return result;
  }
  for (int j = 0; j < n; ++j) {
    const double* zj = Z.data() + static_cast<Eigen::Index>(j) * n;
    ws.w(j) = linalg::dot(zj, Bs.data(), n);
    ws.p(j) = linalg::dot(zj, r.data(), n);
  }
  const double w_norm2 = ws.w.squaredNorm();
  if (!(w_norm2 > 0.0) || !std::isfinite(w_norm2)) {
    return result;
  }
  // Householder v = w - sigma e_1, sigma = -sign(w_1) |w| (no cancellation): (I - beta v v^T) w = sigma e_1.
  const double sigma = ws.w(0) >= 0.0 ? -std::sqrt(w_norm2) : std::sqrt(w_norm2);
  ws.w(0) -= sigma;
  ws.u.setZero();
  for (int j = 0; j < n; ++j) {
    const double* zj = Z.data() + static_cast<Eigen::Index>(j) * n;
    const double vj = ws.w(j);
    for (int i = 0; i < n; ++i) {
      ws.u(i) += zj[i] * vj;
    }
  }
  double mismatch = 0.0;
  for (int i = 0; i < n; ++i) {
    mismatch = std::max(mismatch, std::abs(ws.u(i) + sigma * Z(i, 0) - s(i)));
  }
  result.mismatch = mismatch / s.template lpNorm<Eigen::Infinity>();
  if (!(result.mismatch <= max_mismatch)) {
    return result;
  }
  const double beta = 2.0 / ws.w.squaredNorm();

  const double ru = r.dot(ws.u);
  const double inv_sr = 1.0 / sr;
  for (int j = 1; j < n; ++j) {
    double* zj = Z.data() + static_cast<Eigen::Index>(j) * n;
    const double a = beta * ws.w(j);                  // z'_j = z_j - a u
    const double c = (ws.p(j) - a * ru) * inv_sr;    // r^T z'_j / s^T r
    for (int i = 0; i < n; ++i) {
      zj[i] -= a * ws.u(i) + c * s(i);
    }
  }
  const double scale = 1.0 / std::sqrt(sr);
  for (int i = 0; i < n; ++i) {
    Z(i, 0) = scale * s(i);
  }
  result.applied = true;
  return result;
}

}  // namespace pkc::optim
