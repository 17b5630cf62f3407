#pragma once
// Seed eq. (28): l_MM = sqrt(det(J J^T)) (Yoshikawa), with
// dl_MM/dq_i = l_MM trace((J J^T)^-1 (dJ/dq_i) J^T). Needs an evaluation with first-order derivatives.

#include "control/ik/chain_evaluation.hpp"

#include <Eigen/Core>

#include <type_traits>

namespace pkc {

template <int N, int M>
double manipulability(const ChainEvaluation<N, M>& eval, std::type_identity_t<Eigen::Matrix<double, N, 1>>* gradient)
{
  if (gradient != nullptr) {
    *gradient = manipulability_gradient(eval.pinv, eval.dJ);
  }
  return eval.pinv.manipulability;
}

}  // namespace pkc
