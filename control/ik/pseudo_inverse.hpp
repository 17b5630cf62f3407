#pragma once
// Jacobian pseudo-inverse J# = J^T (J J^T + lambda^2 I)^-1, nullspace projector N = I - J# J, the
// derivative of their action J# r + N v on fixed vectors (seed eqs. 10b, 10c applied to r and v),
// plus the manipulability m = sqrt(det(J J^T)).
//
// Damping (singularity-robust inverse, Nakamura & Hanafusa 1986): lambda^2 = lambda_max^2
// (1 - m / m_threshold)^2 while m < m_threshold, else 0: continuous with its slope at the
// threshold, so J#, N and their derivatives have no kink there for the optimiser to meet. With
// m_threshold = 0 (the default) J# is the exact Moore–Penrose inverse, as in the seed. While
// damping is active J# J != I, so the task is tracked only approximately and N is not an exact
// projector: that is the price of bounded joint speeds at a singularity. The derivatives include
// the dependence of lambda^2 on q.

#include "control/per_joint.hpp"
#include "optim/linalg/cholesky.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <limits>

namespace pkc {

struct PseudoInverseSettings {
  double manipulability_threshold = 0.0;  // m below which damping starts; 0 = never damp
  double max_damping_sq = 1e-4;           // lambda_max^2 reached at m = 0
};

enum class PseudoInverseStatus { ok, damped, singular };

template <int N, int M>
struct PseudoInverse {
  Eigen::Matrix<double, N, M> J_pinv;
  Eigen::Matrix<double, N, N> nullspace;        // N = I - J# J
  Eigen::Matrix<double, M, M> gram_factor;       // Cholesky factor of J J^T + lambda^2 I
  Eigen::Matrix<double, M, N> gram_inv_J;        // (J J^T)^-1 J, undamped; gives dm/dq
  double manipulability = 0.0;
  double damping_sq = 0.0;
  double damping_sq_slope = 0.0;                 // dlambda^2/dm while damping is active, else 0
  PseudoInverseStatus status = PseudoInverseStatus::singular;
};

template <int N, int M>
PseudoInverseStatus compute_pseudo_inverse(const Eigen::Matrix<double, M, N>& J, const PseudoInverseSettings& settings,
                                           PseudoInverse<N, M>& out)
{
  Eigen::Matrix<double, M, M> gram;
  gram.noalias() = J * J.transpose();
  Eigen::Matrix<double, M, M> factor = gram;
  if (linalg::cholesky_factor(factor)) {
    out.manipulability = std::sqrt(linalg::cholesky_determinant(factor));
    out.gram_inv_J = J;
    linalg::cholesky_solve_in_place(factor, out.gram_inv_J);
  } else {
    out.manipulability = 0.0;
    out.gram_inv_J.setZero();
  }
  const double m_ratio =
      settings.manipulability_threshold > 0.0 ? out.manipulability / settings.manipulability_threshold : 1.0;
  const bool damped = m_ratio < 1.0;
  const double gap = 1.0 - m_ratio;
  out.damping_sq = damped ? settings.max_damping_sq * gap * gap : 0.0;
  out.damping_sq_slope = damped ? -2.0 * settings.max_damping_sq * gap / settings.manipulability_threshold : 0.0;

  out.gram_factor = gram;
  out.gram_factor.diagonal().array() += out.damping_sq;
  if (!linalg::cholesky_factor(out.gram_factor)) {
    // Not the last configuration's inverse: a caller that ignores the status gets NaN, which its
    // finiteness checks catch, instead of a finite but stale J# and N.
    out.J_pinv.setConstant(std::numeric_limits<double>::quiet_NaN());
    out.nullspace.setConstant(std::numeric_limits<double>::quiet_NaN());
    out.status = PseudoInverseStatus::singular;
    return out.status;
  }
  Eigen::Matrix<double, M, N> X = J;
  linalg::cholesky_solve_in_place(out.gram_factor, X);
  out.J_pinv = X.transpose();
  out.nullspace.setIdentity();
  out.nullspace.noalias() -= out.J_pinv * J;
  out.status = out.damping_sq > 0.0 ? PseudoInverseStatus::damped : PseudoInverseStatus::ok;
  return out.status;
}

// dm/dq_i = m trace((J J^T)^-1 dJ_i J^T)  (gradient of l_MM, seed eq. 28).
template <int N, int M>
Eigen::Matrix<double, N, 1> manipulability_gradient(const PseudoInverse<N, M>& p,
                                                    const PerJoint<Eigen::Matrix<double, M, N>, N>& dJ)
{
  Eigen::Matrix<double, N, 1> g;
  for (int i = 0; i < N; ++i) {
    g(i) = p.manipulability * p.gram_inv_J.cwiseProduct(dJ[i]).sum();
  }
  return g;
}

// d/dq_i (J# r + N v) for fixed r and v: N dJ_i^T y - J# (dJ_i s + dlambda^2/dq_i y), with
// y = A^-1 (r - J v), s = J# r + N v and the damped gram matrix A = J J^T + lambda^2(q) I. It
// follows from seed eqs. (10b), (10c), dJ#_i = dJ_i^T A^-1 - J# (dJ_i J^T + J dJ_i^T
// + dlambda^2/dq_i I) A^-1 and dN_i = -dJ#_i J - J# dJ_i, with J^T y = J# (r - J v). Applied to the
// vectors instead of forming every dJ#_i and dN_i: O(N^3 + M N^2) instead of O(M N^3).
template <int N, int M>
void pseudo_inverse_action_derivative(const Eigen::Matrix<double, M, N>& J,
                                      const PerJoint<Eigen::Matrix<double, M, N>, N>& dJ, const PseudoInverse<N, M>& p,
                                      const Eigen::Matrix<double, M, 1>& r, const Eigen::Matrix<double, N, 1>& v,
                                      Eigen::Matrix<double, N, N>& d_action)
{
  Eigen::Matrix<double, M, 1> y = r;
  y.noalias() -= J * v;
  linalg::cholesky_solve_in_place(p.gram_factor, y);
  Eigen::Matrix<double, N, 1> s;
  s.noalias() = p.J_pinv * r;
  s.noalias() += p.nullspace * v;
  Eigen::Matrix<double, N, N> dJt_y;
  Eigen::Matrix<double, M, N> dJ_s;
  for (int i = 0; i < N; ++i) {
    dJt_y.col(i).noalias() = dJ[i].transpose() * y;
    dJ_s.col(i).noalias() = dJ[i] * s;
  }
  if (p.damping_sq_slope != 0.0) {
    dJ_s.noalias() += y * (p.damping_sq_slope * manipulability_gradient(p, dJ)).transpose();
  }
  d_action.noalias() = p.nullspace * dJt_y;
  d_action.noalias() -= p.J_pinv * dJ_s;
}

}  // namespace pkc
