#pragma once
// Forward kinematics of every frame of a modified-DH chain, and the point Jacobian of any point
// moving with a frame.

#include "control/robot_model.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>

namespace pkc {

// Pose of every frame in the base frame: 0 = base, 1..N = joint frames, N+1 = flange.
// The joint axis of frame i is rotation[i].col(2).
template <int N>
struct FrameKinematics {
  std::array<Eigen::Vector3d, N + 2> origin;
  std::array<Eigen::Matrix3d, N + 2> rotation;

  [[nodiscard]] Eigen::Vector3d axis(int frame) const { return rotation[frame].col(2); }
};

namespace detail {

// Applies T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d) to the parent pose.
inline void apply_modified_dh(const DhParameters& dh, double theta, const Eigen::Matrix3d& R_parent,
                              const Eigen::Vector3d& p_parent, Eigen::Matrix3d& R, Eigen::Vector3d& p)
{
  const double ca = std::cos(dh.alpha);
  const double sa = std::sin(dh.alpha);
  const double ct = std::cos(theta + dh.theta);
  const double st = std::sin(theta + dh.theta);
  Eigen::Matrix3d R_local;
  R_local << ct, -st, 0.0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca;
  R.noalias() = R_parent * R_local;
  p = p_parent + dh.a * R_parent.col(0) + dh.d * R.col(2);
}

}  // namespace detail

template <int N, int M, int C>
void forward_kinematics(const RobotModel<N, M, C>& model, const Eigen::Matrix<double, N, 1>& q,
                        FrameKinematics<N>& frames)
{
  frames.rotation[0].setIdentity();
  frames.origin[0].setZero();
  for (int i = 0; i < N; ++i) {
    detail::apply_modified_dh(model.joints[static_cast<std::size_t>(i)], q(i), frames.rotation[i],
                              frames.origin[i], frames.rotation[i + 1], frames.origin[i + 1]);
  }
  detail::apply_modified_dh(model.flange, 0.0, frames.rotation[N], frames.origin[N],
                            frames.rotation[N + 1], frames.origin[N + 1]);
}

// Linear-velocity Jacobian of a point that moves rigidly with `frame`:
// column j holds z_j x (point - o_j) for the joints that move the frame, zero otherwise.
template <int N>
Eigen::Matrix<double, 3, N> point_jacobian(const FrameKinematics<N>& frames, int frame,
                                           const Eigen::Vector3d& point)
{
  Eigen::Matrix<double, 3, N> Jp = Eigen::Matrix<double, 3, N>::Zero();
  const int moving_joints = frame < N ? frame : N;
  for (int j = 0; j < moving_joints; ++j) {
    Jp.col(j) = frames.axis(j + 1).cross(point - frames.origin[j + 1]);
  }
  return Jp;
}

}  // namespace pkc
