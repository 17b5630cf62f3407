#pragma once
// Seed eq. (27): l_u = 1/2 |u|^2.

#include <Eigen/Core>

#include <type_traits>

namespace pkc {

template <int N>
double control_penalty(const Eigen::Matrix<double, N, 1>& u, std::type_identity_t<Eigen::Matrix<double, N, 1>>* gradient)
{
  if (gradient != nullptr) {
    *gradient = u;
  }
  return 0.5 * u.squaredNorm();
}

}  // namespace pkc
