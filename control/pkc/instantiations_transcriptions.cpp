// Explicit instantiations of direct collocation, the indirect gradient method and the
// forward-difference wrapper for both robot models, so that the core's rules (no exceptions,
// no RTTI, -Werror, no heap symbols on Cortex-M7) are checked on their object code: the Panda at
// the B3 MPC size (15 nodes), the planar arm at the B1 size of a 2 s trajectory (21 nodes).

#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/collocation_problem.hpp"
#include "control/pkc/indirect_gradient_method.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "optim/conjugate_gradient.hpp"
#include "optim/forward_difference_problem.hpp"
#include "optim/sqp_solver.hpp"

namespace pkc {

using PandaObjective = WeightedObjective<7, 6, 6>;
using PlanarObjective = WeightedObjective<4, 2, 4>;
inline constexpr LimitRows kPositionVelocity{true, true, false};
inline constexpr LimitRows kAllLimitRows{true, true, true};

template class CollocationProblem<models::Panda, 15, IkLevel::velocity, kPositionVelocity, true, PandaObjective>;
template class CollocationProblem<models::Panda, 15, IkLevel::acceleration, kAllLimitRows, true, PandaObjective>;
template class CollocationProblem<models::Planar4, 21, IkLevel::velocity, kNoLimitRows, false, PlanarObjective>;
template class CollocationProblem<models::Planar4, 21, IkLevel::acceleration, kAllLimitRows, false, PlanarObjective>;
template class optim::SqpSolver<
    CollocationProblem<models::Panda, 15, IkLevel::velocity, kPositionVelocity, true, PandaObjective>>;

template class IndirectGradientMethod<models::Panda, 15, IkLevel::velocity, PandaObjective>;
template class IndirectGradientMethod<models::Planar4, 21, IkLevel::velocity, PlanarObjective>;
template class IndirectGradientMethod<models::Planar4, 11, IkLevel::acceleration, PlanarObjective>;
template class optim::ConjugateGradient<
    IndirectGradientMethod<models::Planar4, 21, IkLevel::velocity, PlanarObjective>::Sweeps>;

// Benchmark B2: both direct transcriptions of the planar obstacle scenario with forward differences.
template class optim::ForwardDifferenceProblem<
    ShootingProblem<models::Planar4, 21, IkLevel::velocity, kAllLimitRows, false, PlanarObjective>>;
template class optim::ForwardDifferenceProblem<
    CollocationProblem<models::Planar4, 21, IkLevel::velocity, kAllLimitRows, false, PlanarObjective>>;
template class optim::SqpSolver<optim::ForwardDifferenceProblem<
    CollocationProblem<models::Planar4, 21, IkLevel::velocity, kAllLimitRows, false, PlanarObjective>>>;

}  // namespace pkc
