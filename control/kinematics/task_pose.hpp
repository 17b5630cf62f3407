#pragma once
// Task-space pose of the flange and the task error w_d - w with its analytic derivative.
// Orientation error: vector part of the quaternion error Q_d Q^-1 (Siciliano et al., Robotics,
// eq. 3.91): e_O = eta eps_d - eta_d eps - eps_d x eps.

#include "control/kinematics/forward_kinematics.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pkc {

struct TaskPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

template <int N>
TaskPose flange_pose(const FrameKinematics<N>& frames)
{
  TaskPose pose;
  pose.position = frames.origin[N + 1];
  pose.orientation = Eigen::Quaterniond(frames.rotation[N + 1]);
  return pose;
}

namespace detail {

// The current quaternion's sign is chosen in the desired one's hemisphere so that the error is
// the short way round and continuous in q.
inline Eigen::Quaterniond aligned_with(const Eigen::Quaterniond& q, const Eigen::Quaterniond& reference)
{
  return q.coeffs().dot(reference.coeffs()) < 0.0 ? Eigen::Quaterniond(-q.coeffs()) : q;
}

}  // namespace detail

// e = w_d - w (M = 2: x, y; M = 6: position, then quaternion-error vector part).
template <int M>
Eigen::Matrix<double, M, 1> task_error(const TaskPose& desired, const TaskPose& actual)
{
  Eigen::Matrix<double, M, 1> e;
  const Eigen::Vector3d dp = desired.position - actual.position;
  if constexpr (M == 6) {
    const Eigen::Quaterniond q = detail::aligned_with(actual.orientation, desired.orientation);
    const Eigen::Quaterniond& qd = desired.orientation;
    e.template head<3>() = dp;
    e.template tail<3>() = q.w() * qd.vec() - qd.w() * q.vec() - qd.vec().cross(q.vec());
  } else {
    e = dp.template head<2>();
  }
  return e;
}

// de/dq given the flange Jacobian J. The position rows are -J; the orientation rows follow from
// the quaternion propagation d eta = -1/2 eps^T omega, d eps = 1/2 (eta I - [eps]x) omega.
template <int N, int M>
void task_error_jacobian(const TaskPose& desired, const TaskPose& actual, const Eigen::Matrix<double, M, N>& J,
                         Eigen::Matrix<double, M, N>& de_dq)
{
  if constexpr (M == 6) {
    const Eigen::Quaterniond q = detail::aligned_with(actual.orientation, desired.orientation);
    const Eigen::Quaterniond& qd = desired.orientation;
    Eigen::Matrix3d eps_cross;
    eps_cross << 0.0, -q.z(), q.y(), q.z(), 0.0, -q.x(), -q.y(), q.x(), 0.0;
    Eigen::Matrix3d epsd_cross;
    epsd_cross << 0.0, -qd.z(), qd.y(), qd.z(), 0.0, -qd.x(), -qd.y(), qd.x(), 0.0;
    const Eigen::Matrix3d E = 0.5 * (q.w() * Eigen::Matrix3d::Identity() - eps_cross);
    const Eigen::Matrix3d d_eps_part = -(qd.w() * Eigen::Matrix3d::Identity() + epsd_cross) * E;
    de_dq.template topRows<3>() = -J.template topRows<3>();
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d omega = J.template block<3, 1>(3, i);
      const double d_eta = -0.5 * q.vec().dot(omega);
      de_dq.template block<3, 1>(3, i) = qd.vec() * d_eta + d_eps_part * omega;
    }
  } else {
    de_dq = -J;
  }
}

}  // namespace pkc
