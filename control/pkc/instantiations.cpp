// Explicit instantiations of the Panda's PKC, so the core rules (no exceptions, no RTTI, -Werror,
// no heap symbols on Cortex-M7) are checked on the MPC itself: the B3 controller with the in-house
// SQP, with joint-space controls and in nullspace coordinates (planar4's: instantiations_planar4.cpp).

#include "control/models/panda.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/pkc/weighted_objective.hpp"

namespace pkc {

template class PredictiveController<models::Panda, 15, IkLevel::velocity, LimitRows{true, true, false},
                                    WeightedObjective<7, 6, 6>>;
template class PredictiveController<models::Panda, 15, IkLevel::velocity, LimitRows{true, true, false},
                                    WeightedObjective<7, 6, 6>, ControlCoordinates::nullspace_basis>;

}  // namespace pkc
