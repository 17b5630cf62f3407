#pragma once
// Seed eq. (25): l_Cmf = 1/2 |q - q_cmf|^2.

#include "control/robot_model.hpp"

#include <Eigen/Core>

#include <type_traits>

namespace pkc {

template <int N, int M, int C>
double comfort_pose(const RobotModel<N, M, C>& model, const Eigen::Matrix<double, N, 1>& q,
                    std::type_identity_t<Eigen::Matrix<double, N, 1>>* gradient)
{
  const Eigen::Matrix<double, N, 1> dq = q - Eigen::Map<const Eigen::Matrix<double, N, 1>>(model.q_comfort.data());
  if (gradient != nullptr) {
    *gradient = dq;
  }
  return 0.5 * dq.squaredNorm();
}

}  // namespace pkc
