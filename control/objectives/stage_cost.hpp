#pragma once
// The running cost l(q, u) of the PKC problem (seed eq. 3a): a weighted sum of the secondary
// objectives. Benchmarks pick the weights (B1: 4 l_Jla + 2 l_Cmf + l_u; B3: -l_MM + 0.001 l_u).

#include "control/ik/chain_evaluation.hpp"
#include "control/objectives/comfort_pose.hpp"
#include "control/objectives/control_penalty.hpp"
#include "control/objectives/joint_limit_avoidance.hpp"
#include "control/objectives/manipulability.hpp"

#include <Eigen/Core>

#include <type_traits>

namespace pkc {

struct ObjectiveWeights {
  double joint_limits = 0.0;    // l_Jla, eq. 24
  double comfort = 0.0;         // l_Cmf, eq. 25
  double control = 0.0;         // l_u, eq. 27
  double manipulability = 0.0;  // l_MM, eq. 28 (negative to maximise)
  double q_soft = 0.3;          // soft band of l_Jla [rad]
};

// l and its gradients; grad_q needs eval with first-order derivatives when manipulability != 0.
template <int N, int M, int C>
double stage_cost(const RobotModel<N, M, C>& model, const ChainEvaluation<N, M>& eval,
                  const Eigen::Matrix<double, N, 1>& u, const ObjectiveWeights& w,
                  std::type_identity_t<Eigen::Matrix<double, N, 1>>* grad_q,
                  std::type_identity_t<Eigen::Matrix<double, N, 1>>* grad_u)
{
  double l = 0.0;
  Eigen::Matrix<double, N, 1> g;
  Eigen::Matrix<double, N, 1>* g_ptr = grad_q != nullptr ? &g : nullptr;
  if (grad_q != nullptr) {
    grad_q->setZero();
  }
  if (w.joint_limits != 0.0) {
    l += w.joint_limits * joint_limit_avoidance(model, eval.q, w.q_soft, g_ptr);
    if (grad_q != nullptr) {
      *grad_q += w.joint_limits * g;
    }
  }
  if (w.comfort != 0.0) {
    l += w.comfort * comfort_pose(model, eval.q, g_ptr);
    if (grad_q != nullptr) {
      *grad_q += w.comfort * g;
    }
  }
  if (w.manipulability != 0.0) {
    l += w.manipulability * manipulability(eval, g_ptr);
    if (grad_q != nullptr) {
      *grad_q += w.manipulability * g;
    }
  }
  l += w.control * control_penalty(u, grad_u);
  if (grad_u != nullptr) {
    *grad_u *= w.control;
  }
  return l;
}

}  // namespace pkc
