#pragma once
// Running cost with collision avoidance: the weighted secondary objectives plus
// w_CA l_CA(q, t) (seed eq. 26) against a collision world whose obstacles may move, evaluated at
// the node time so the horizon sees where the obstacles will be.

#include "control/objectives/collision_avoidance.hpp"
#include "control/pkc/weighted_objective.hpp"

#include <Eigen/Core>

namespace pkc {

template <int N, int M, int C, typename World>
struct CollisionAwareObjective {
  WeightedObjective<N, M, C> secondary;
  double collision_weight = 0.0;
  const World* world = nullptr;
  CollisionAvoidanceSettings collision;

  double operator()(const RobotModel<N, M, C>& model, const ChainEvaluation<N, M>& eval,
                    const Eigen::Matrix<double, N, 1>& u, double t, Eigen::Matrix<double, N, 1>* grad_q,
                    Eigen::Matrix<double, N, 1>* grad_u) const
  {
    double l = secondary(model, eval, u, t, grad_q, grad_u);
    if (collision_weight == 0.0 || world == nullptr) {
      return l;
    }
    Eigen::Matrix<double, N, 1> g;
    l += collision_weight * collision_avoidance_cost(model, eval.frames, *world, t, collision,
                                                     grad_q != nullptr ? &g : nullptr);
    if (grad_q != nullptr) {
      *grad_q += collision_weight * g;
    }
    return l;
  }
};

}  // namespace pkc
