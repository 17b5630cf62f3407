// Explicit instantiations of the planar4 PKC under the core rules (no exceptions, no RTTI,
// -Werror, no heap symbols on Cortex-M7): shooting on the acceleration level with the in-house
// SQP, and the MPC in the arm's two-dimensional nullspace, whose basis alignment takes an SVD. A
// unit of its own beside the Panda's, so the two compile in parallel.

#include "control/models/planar4.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "control/pkc/weighted_objective.hpp"

namespace pkc {

template class PredictiveController<models::Planar4, 11, IkLevel::velocity, LimitRows{true, true, false},
                                    WeightedObjective<4, 2, 4>, ControlCoordinates::nullspace_basis>;
template class ShootingProblem<models::Planar4, 11, IkLevel::acceleration, LimitRows{true, true, true}, true,
                               WeightedObjective<4, 2, 4>>;
template class optim::SqpSolver<ShootingProblem<models::Planar4, 11, IkLevel::acceleration,
                                                LimitRows{true, true, true}, true, WeightedObjective<4, 2, 4>>>;

}  // namespace pkc
