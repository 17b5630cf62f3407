// Explicit instantiations of the PKC for the configurations the project runs, so the core rules
// (no exceptions, no RTTI, -Werror, no heap symbols on Cortex-M7) are checked on the MPC itself:
// the Panda's B3 controller with the in-house SQP (joint-space controls and nullspace coordinates),
// planar4 shooting on both IK levels, and planar4's MPC in its two-dimensional nullspace (whose
// basis alignment takes an SVD).

#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "control/pkc/weighted_objective.hpp"

namespace pkc {

template class PredictiveController<models::Panda, 15, IkLevel::velocity, LimitRows{true, true, false},
                                    WeightedObjective<7, 6, 6>>;
template class PredictiveController<models::Panda, 15, IkLevel::velocity, LimitRows{true, true, false},
                                    WeightedObjective<7, 6, 6>, ControlCoordinates::nullspace_basis>;
template class PredictiveController<models::Planar4, 11, IkLevel::velocity, LimitRows{true, true, false},
                                    WeightedObjective<4, 2, 4>, ControlCoordinates::nullspace_basis>;
template class ShootingProblem<models::Planar4, 11, IkLevel::acceleration, LimitRows{true, true, true}, true,
                               WeightedObjective<4, 2, 4>>;
template class optim::SqpSolver<ShootingProblem<models::Planar4, 11, IkLevel::acceleration,
                                                LimitRows{true, true, true}, true, WeightedObjective<4, 2, 4>>>;

}  // namespace pkc
