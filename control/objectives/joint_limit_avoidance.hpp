#pragma once
// Seed eq. (24), on both limits: l_Jla = sum_i 1/2 ((q_i - q_a,i) / q_soft)^2 where q_i has entered
// the soft band of width q_soft inside its upper (q_a = q_max - q_soft) or lower
// (q_a = q_min + q_soft) limit; zero elsewhere. C^1 at the band edge.

#include "control/robot_model.hpp"

#include <Eigen/Core>

#include <type_traits>

namespace pkc {

template <int N, int M, int C>
double joint_limit_avoidance(const RobotModel<N, M, C>& model, const Eigen::Matrix<double, N, 1>& q, double q_soft,
                             std::type_identity_t<Eigen::Matrix<double, N, 1>>* gradient)
{
  double l = 0.0;
  const double inv_sq = 1.0 / (q_soft * q_soft);
  for (int i = 0; i < N; ++i) {
    const double upper_band = model.q_max[static_cast<std::size_t>(i)] - q_soft;
    const double lower_band = model.q_min[static_cast<std::size_t>(i)] + q_soft;
    double excess = 0.0;
    if (q(i) > upper_band) {
      excess = q(i) - upper_band;
    } else if (q(i) < lower_band) {
      excess = q(i) - lower_band;
    }
    // Outside the bands the term is zero even for q_soft = 0 (0 * inf would be NaN).
    const double slope = excess != 0.0 ? excess * inv_sq : 0.0;
    l += 0.5 * excess * slope;
    if (gradient != nullptr) {
      (*gradient)(i) = slope;
    }
  }
  return l;
}

}  // namespace pkc
