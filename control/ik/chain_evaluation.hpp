#pragma once
// Everything the differential IK and the objectives need at one configuration q, computed once:
// frames, flange pose, J, J#, N and (optionally) dJ/dq, from which the derivatives of J# and N
// follow applied to vectors (pseudo_inverse_action_derivative). A workspace in the
// Pinocchio sense: sized by the model, filled in place, never allocates.

#include "control/ik/pseudo_inverse.hpp"
#include "control/kinematics/forward_kinematics.hpp"
#include "control/kinematics/jacobian.hpp"
#include "control/kinematics/task_pose.hpp"

#include <Eigen/Core>

#include <array>

namespace pkc {

enum class Derivatives { none, first_order };

template <int N, int M>
struct ChainEvaluation {
  Eigen::Matrix<double, N, 1> q;
  FrameKinematics<N> frames;
  TaskPose pose;
  Eigen::Matrix<double, M, N> J;
  JacobianDerivatives<N, M> dJ;                     // filled with Derivatives::first_order
  PseudoInverse<N, M> pinv;
};

template <int N, int M, int C>
PseudoInverseStatus evaluate_chain(const RobotModel<N, M, C>& model, const Eigen::Matrix<double, N, 1>& q,
                                   const PseudoInverseSettings& settings, Derivatives derivatives,
                                   ChainEvaluation<N, M>& eval)
{
  eval.q = q;
  forward_kinematics(model, q, eval.frames);
  eval.pose = flange_pose(eval.frames);
  flange_jacobian(model, eval.frames, eval.J);
  const PseudoInverseStatus status = compute_pseudo_inverse(eval.J, settings, eval.pinv);
  if (derivatives == Derivatives::first_order) {
    flange_jacobian_derivatives(model, eval.frames, eval.dJ);
  }
  return status;
}

}  // namespace pkc
