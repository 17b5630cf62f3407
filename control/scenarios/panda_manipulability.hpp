#pragma once
// Scenario panda-manipulability (shared/spec/scenarios.md; benchmark B3 and the default demo):
// from the comfort pose, the flange moves in a straight line to (0.15, 0.55, 0.20) m in 6 s with
// its orientation held, and the PKC maximises manipulability over a 1.5 s horizon.

#include "control/models/panda.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/pkc/weighted_objective.hpp"

#include <Eigen/Core>

namespace pkc::scenarios::panda_manipulability {

inline constexpr double duration = 6.0;
// 15 nodes u_1..u_15 at h_PKC = 0.1 s, as in the reference implementation of benchmarks.md (u_1 fixed
// by continuity, 98 free variables, its 392 one-sided position and velocity limits here as 196
// two-sided rows).
inline constexpr int horizon_nodes = 15;
inline constexpr LimitRows limits{true, true, false};
inline constexpr double asc_gain = 50.0;  // ASC u = k grad l_MM (scenarios.md)

using Objective = WeightedObjective<7, 6, 6>;
using Controller = PredictiveController<models::Panda, horizon_nodes, IkLevel::velocity, limits, Objective>;
// The same PKC with one variable per node: the controls' coordinates in a nullspace basis.
using NullspaceController = PredictiveController<models::Panda, horizon_nodes, IkLevel::velocity, limits, Objective,
                                                 ControlCoordinates::nullspace_basis>;

inline Eigen::Vector3d goal() { return {0.15, 0.55, 0.20}; }
inline Eigen::Matrix<double, 7, 1> start() { return Eigen::Matrix<double, 7, 1>(models::panda().q_comfort.data()); }

// l = -l_MM + 0.001 l_u (the small control penalty makes the problem well posed).
inline Objective objective() { return Objective{{0.0, 0.0, 0.001, -1.0, 0.3}}; }

inline StraightLineTrajectory<6> trajectory()
{
  ChainEvaluation<7, 6> e;
  evaluate_chain(models::panda(), start(), PseudoInverseSettings{}, Derivatives::none, e);
  return StraightLineTrajectory<6>(e.pose, goal(), duration);
}

// KKT tolerances of 1e-6 on stationarity and complementarity (the cost is O(0.1)), 1e-8 on the
// joint limits; at most 50 SQP iterations per horizon.
inline PredictiveControllerSettings controller_settings(InitialGuess guess)
{
  PredictiveControllerSettings s;
  s.initial_guess = guess;
  s.asc_gain = asc_gain;
  s.sqp.max_iterations = 50;
  s.sqp.stationarity_tolerance = 1e-6;
  s.sqp.complementarity_tolerance = 1e-6;
  s.sqp.feasibility_tolerance = 1e-8;
  return s;
}

}  // namespace pkc::scenarios::panda_manipulability
