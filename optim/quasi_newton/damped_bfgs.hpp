#pragma once
// BFGS update of a Hessian approximation B with Powell's damping (Powell 1978, "A fast
// algorithm for nonlinearly constrained optimization calculations", LNM 630), which keeps B
// positive definite when the Lagrangian's curvature along s is negative.

#include "optim/types.hpp"

namespace pkc::optim {

struct BfgsUpdate {
  bool applied = false;  // false: step too small or curvature unusable, B unchanged
  bool damped = false;   // y was replaced by theta y + (1 - theta) B s
};

// B <- B - (B s)(B s)^T / (s^T B s) + r r^T / (s^T r), with r = y, or with Powell's damped
// r = theta y + (1 - theta) B s when damping is on and s^T y < 0.2 s^T B s. Bs is workspace.
template <int n>
BfgsUpdate damped_bfgs_update(Matrix<n, n>& B, const Vector<n>& s, Vector<n>& y, Vector<n>& Bs, bool damping)
{
  BfgsUpdate result;
  Bs.setZero();
  for (int k = 0; k < n; ++k) {
    const double* Bk = B.data() + static_cast<Eigen::Index>(k) * n;
    const double sk = s(k);
    for (int i = 0; i < n; ++i) {
      Bs(i) += Bk[i] * sk;
    }
  }
  const double sBs = s.dot(Bs);
  double sy = s.dot(y);
  if (!(sBs > 0.0)) {
    return result;
  }
  if (damping && sy < 0.2 * sBs) {
    const double theta = 0.8 * sBs / (sBs - sy);
    y = theta * y + (1.0 - theta) * Bs;
    sy = s.dot(y);
    result.damped = true;
  }
  // Without damping the caller's line search guarantees s^T y > 0 (Wolfe); still guard.
  if (!(sy > 1e-300) || !(sy > 1e-14 * sBs)) {
    return result;
  }
  for (int j = 0; j < n; ++j) {
    double* Bj = B.data() + static_cast<Eigen::Index>(j) * n;
    const double yj = y(j) / sy;
    const double bj = Bs(j) / sBs;
    for (int i = 0; i < n; ++i) {
      Bj[i] += y(i) * yj - Bs(i) * bj;
    }
  }
  result.applied = true;
  return result;
}

}  // namespace pkc::optim
