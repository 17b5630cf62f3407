#pragma once
// Random joint configurations inside the limits and away from singularities, for derivative checks.

#include "control/ik/chain_evaluation.hpp"
#include "optim/splitmix64.hpp"

#include <Eigen/Core>

namespace pkc::test {

template <int N, int M, int C>
Eigen::Matrix<double, N, 1> random_configuration(const RobotModel<N, M, C>& model, SplitMix64& rng,
                                                 double min_manipulability)
{
  ChainEvaluation<N, M> eval;
  for (;;) {
    Eigen::Matrix<double, N, 1> q;
    for (int i = 0; i < N; ++i) {
      const auto idx = static_cast<std::size_t>(i);
      const double margin = 0.1 * (model.q_max[idx] - model.q_min[idx]);
      q(i) = rng.uniform(model.q_min[idx] + margin, model.q_max[idx] - margin);
    }
    evaluate_chain(model, q, PseudoInverseSettings{}, Derivatives::none, eval);
    if (eval.pinv.manipulability > min_manipulability) {
      return q;
    }
  }
}

template <int N>
Eigen::Matrix<double, N, 1> random_vector(SplitMix64& rng, double magnitude)
{
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    v(i) = rng.uniform(-magnitude, magnitude);
  }
  return v;
}

}  // namespace pkc::test
