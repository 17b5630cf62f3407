#pragma once
// Powell's damping of the BFGS pair (Powell 1978, "A fast algorithm for nonlinearly constrained
// optimization calculations", LNM 630), which keeps the updated model
//   B+ = B - (B s)(B s)^T / (s^T B s) + r r^T / (s^T r)
// positive definite when the Lagrangian's curvature along s is negative. The model itself is
// carried as an inverse factor (inverse_factor_update.hpp); this step needs only B s.

#include "optim/types.hpp"

namespace pkc::optim {

struct BfgsUpdate {
  bool applied = false;  // false: step too small or curvature unusable, skip the update
  bool damped = false;   // y was replaced by theta y + (1 - theta) B s
};

// Turns y into the r of the update: r = y, or with damping on and s^T y < 0.2 s^T B s Powell's
// r = theta y + (1 - theta) B s, theta = 0.8 s^T B s / (s^T B s - s^T y), so s^T r = 0.2 s^T B s.
template <int n>
BfgsUpdate powell_damping(const Vector<n>& s, Vector<n>& y, const Vector<n>& Bs, bool damping)
{
  BfgsUpdate result;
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
  result.applied = sy > 1e-300 && sy > 1e-14 * sBs;
  return result;
}

}  // namespace pkc::optim
