#pragma once
// Desired task-space motion at one instant: w_d, wd_dot, wd_ddot.

#include "control/kinematics/task_pose.hpp"

#include <Eigen/Core>

namespace pkc {

template <int M>
struct TaskReference {
  TaskPose pose;                                                     // w_d
  Eigen::Matrix<double, M, 1> velocity = Eigen::Matrix<double, M, 1>::Zero();      // wd_dot (linear, then angular)
  Eigen::Matrix<double, M, 1> acceleration = Eigen::Matrix<double, M, 1>::Zero();  // wd_ddot
};

}  // namespace pkc
