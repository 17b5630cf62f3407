#pragma once
// Automatic Supervisory Control: u = -k grad_q l(q), the local gradient law of a secondary
// objective (seed eq. 1 with u chosen locally). With weights.manipulability = -1 this is
// u = k grad l_MM; gain = 0 gives RMRC (u = 0). The servo's fallback and the ASC planner use it.

#include "control/ik/chain_evaluation.hpp"
#include "control/objectives/stage_cost.hpp"

#include <Eigen/Core>

namespace pkc::firmware {

struct AscLaw {
  double gain = 0.0;        // k [rad/s per unit of gradient]
  ObjectiveWeights weights;  // l(q); the control term l_u is not part of the local law

  // The law needs dJ/dq (the manipulability gradient) only when it is active.
  [[nodiscard]] constexpr Derivatives needs() const
  {
    return gain != 0.0 && weights.manipulability != 0.0 ? Derivatives::first_order : Derivatives::none;
  }

  template <int N, int M, int C>
  [[nodiscard]] Eigen::Matrix<double, N, 1> control(const RobotModel<N, M, C>& model, const ChainEvaluation<N, M>& eval) const
  {
    Eigen::Matrix<double, N, 1> u = Eigen::Matrix<double, N, 1>::Zero();
    if (gain == 0.0) {
      return u;
    }
    ObjectiveWeights state_only = weights;
    state_only.control = 0.0;
    Eigen::Matrix<double, N, 1> grad_q;
    stage_cost(model, eval, u, state_only, &grad_q, nullptr);
    u = -gain * grad_q;
    return u;
  }
};

// The panda-manipulability scenario's ASC (shared/spec/scenarios.md): u = 50 grad l_MM.
inline constexpr AscLaw manipulability_asc(double gain = 50.0)
{
  AscLaw law;
  law.gain = gain;
  law.weights.manipulability = -1.0;
  return law;
}

}  // namespace pkc::firmware
