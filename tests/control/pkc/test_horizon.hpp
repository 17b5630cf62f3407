#pragma once
// The horizon the PKC transcription tests share: nodes 0.1 s apart from t0 = 0.3 s, a start just
// off the comfort pose, a non-zero initial joint velocity and previous control (so acceleration
// level and the continuity constraint are exercised), and a straight line to `goal` over T.

#include "control/ik/chain_evaluation.hpp"
#include "control/trajectory/straight_line.hpp"

#include <Eigen/Core>

namespace pkc::test {

template <typename Horizon, int N, int M, int C>
void set_up_horizon(Horizon& hz, const RobotModel<N, M, C>& model, const Eigen::Vector3d& goal, double T, int node_count)
{
  using Vec = Eigen::Matrix<double, N, 1>;
  hz.node_count = node_count;
  hz.h = 0.1;
  hz.t0 = 0.3;
  hz.q_initial = Vec(model.q_comfort.data()) + Vec::Constant(0.05);
  hz.qd_initial = Vec::Constant(0.02);
  hz.u_previous = Vec::Constant(0.3);
  ChainEvaluation<N, M> e;
  evaluate_chain(model, hz.q_initial, PseudoInverseSettings{}, Derivatives::none, e);
  hz.sample(StraightLineTrajectory<M>(e.pose, goal, T));
}

}  // namespace pkc::test
