#pragma once
// Geometric Jacobian of the flange, its analytic partial derivatives dJ/dq_k (needed by seed
// eq. 10), its time derivative, and the derivative of the bias acceleration Jdot qd (needed by
// the acceleration-level IK, eq. 2).
//
// Everything follows from two rules for a revolute chain, with z_j the axis of joint j and
// r_j = p_flange - o_j:
//   dz_j/dq_k = z_k x z_j           if k <= j, else 0
//   dr_j/dq_k = z_k x r_j           if k <= j, else z_k x r_k
// and J_j = [z_j x r_j ; z_j] (position-only tasks keep the x, y rows of the first block).
// For k <= j both z_j and r_j turn with joint k, and so does their cross product:
//   dJ_j/dq_k = [z_k x (z_j x r_j) ; z_k x z_j]   if k <= j,   [z_j x (z_k x r_k) ; 0] else,
// one cross product per entry of the linear block (Jacobi's identity on the rules above).

#include "control/kinematics/forward_kinematics.hpp"

#include <Eigen/Core>

#include "control/per_joint.hpp"

#include <array>

namespace pkc {

template <int N, int M>
using JacobianDerivatives = PerJoint<Eigen::Matrix<double, M, N>, N>;  // [k] = dJ/dq_k

namespace detail {

// Axes and lever arms of the chain, the only geometry the derivatives need.
template <int N>
struct ChainGeometry {
  std::array<Eigen::Vector3d, N> z;
  std::array<Eigen::Vector3d, N> r;

  explicit ChainGeometry(const FrameKinematics<N>& frames)
  {
    for (int j = 0; j < N; ++j) {
      z[j] = frames.axis(j + 1);
      r[j] = frames.origin[N + 1] - frames.origin[j + 1];
    }
  }
  [[nodiscard]] Eigen::Vector3d dz(int k, int j) const
  {
    return k <= j ? Eigen::Vector3d(z[k].cross(z[j])) : Eigen::Vector3d::Zero();
  }
  [[nodiscard]] Eigen::Vector3d dr(int k, int j) const { return z[k].cross(k <= j ? r[j] : r[k]); }
  [[nodiscard]] Eigen::Vector3d ddz(int m, int k, int j) const
  {
    return k <= j ? Eigen::Vector3d(dz(m, k).cross(z[j]) + z[k].cross(dz(m, j))) : Eigen::Vector3d::Zero();
  }
  [[nodiscard]] Eigen::Vector3d ddr(int m, int k, int j) const
  {
    const int s = k <= j ? j : k;
    return dz(m, k).cross(r[s]) + z[k].cross(dr(m, s));
  }
};

template <int M, typename Column>
void set_task_column(const Eigen::Vector3d& linear, const Eigen::Vector3d& angular, Column&& column)
{
  if constexpr (M == 6) {
    column.template head<3>() = linear;
    column.template tail<3>() = angular;
  } else {
    column = linear.template head<2>();
  }
}

}  // namespace detail

template <int N, int M, int C>
void flange_jacobian(const RobotModel<N, M, C>&, const FrameKinematics<N>& frames,
                     Eigen::Matrix<double, M, N>& J)
{
  const detail::ChainGeometry<N> g(frames);
  for (int j = 0; j < N; ++j) {
    detail::set_task_column<M>(g.z[j].cross(g.r[j]), g.z[j], J.col(j));
  }
}

template <int N, int M, int C>
void flange_jacobian_derivatives(const RobotModel<N, M, C>&, const FrameKinematics<N>& frames,
                                 JacobianDerivatives<N, M>& dJ)
{
  const detail::ChainGeometry<N> g(frames);
  std::array<Eigen::Vector3d, N> linear;  // z_j x r_j
  for (int j = 0; j < N; ++j) {
    linear[j] = g.z[j].cross(g.r[j]);
  }
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j < N; ++j) {
      if (k <= j) {
        detail::set_task_column<M>(g.z[k].cross(linear[j]), g.dz(k, j), dJ[k].col(j));
      } else {
        detail::set_task_column<M>(g.z[j].cross(linear[k]), Eigen::Vector3d::Zero(), dJ[k].col(j));
      }
    }
  }
}

// Jdot = sum_k dJ/dq_k qd_k.
template <int N, int M>
void jacobian_time_derivative(const JacobianDerivatives<N, M>& dJ, const Eigen::Matrix<double, N, 1>& qd,
                              Eigen::Matrix<double, M, N>& J_dot)
{
  J_dot.setZero();
  for (int k = 0; k < N; ++k) {
    J_dot += dJ[k] * qd(k);
  }
}

// d(Jdot qd)/dq, column m = sum_{k,j} d^2 J_j / (dq_k dq_m) qd_k qd_j.
template <int N, int M, int C>
void bias_acceleration_derivative(const RobotModel<N, M, C>&, const FrameKinematics<N>& frames,
                                  const Eigen::Matrix<double, N, 1>& qd, Eigen::Matrix<double, M, N>& db_dq)
{
  const detail::ChainGeometry<N> g(frames);
  for (int m = 0; m < N; ++m) {
    Eigen::Vector3d linear = Eigen::Vector3d::Zero();
    Eigen::Vector3d angular = Eigen::Vector3d::Zero();
    for (int k = 0; k < N; ++k) {
      for (int j = 0; j < N; ++j) {
        const double w = qd(k) * qd(j);
        if (w == 0.0) {
          continue;
        }
        const Eigen::Vector3d ddz = g.ddz(m, k, j);
        linear += w * (ddz.cross(g.r[j]) + g.dz(k, j).cross(g.dr(m, j)) + g.dz(m, j).cross(g.dr(k, j)) +
                       g.z[j].cross(g.ddr(m, k, j)));
        angular += w * ddz;
      }
    }
    detail::set_task_column<M>(linear, angular, db_dq.col(m));
  }
}

}  // namespace pkc
