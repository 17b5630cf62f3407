#pragma once
// The running cost l(q, u, t) the PKC transcriptions integrate, as a callable so that other
// objectives (collision avoidance against a moving world) compose without touching them.

#include "control/objectives/stage_cost.hpp"

#include <Eigen/Core>

namespace pkc {

template <int N, int M, int C>
struct WeightedObjective {
  ObjectiveWeights weights;

  // l at node time t; gradients optional (grad_q needs an evaluation with first-order derivatives
  // when the manipulability weight is non-zero).
  double operator()(const RobotModel<N, M, C>& model, const ChainEvaluation<N, M>& eval,
                    const Eigen::Matrix<double, N, 1>& u, double /*t*/, Eigen::Matrix<double, N, 1>* grad_q,
                    Eigen::Matrix<double, N, 1>* grad_u) const
  {
    return stage_cost(model, eval, u, weights, grad_q, grad_u);
  }
};

}  // namespace pkc
