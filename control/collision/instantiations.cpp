// Explicit instantiations of the collision templates for the project's robot models, so the core
// checks (pkc_core_strict, toolchain/check-core-symbols) compile every distance and l_CA path.

#include "control/collision/collision_world.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/objectives/collision_avoidance.hpp"

namespace pkc {

template class collision::CollisionWorld<8, 16>;

template double collision_avoidance_cost<7, 6, 6, 8, 16>(const models::Panda&, const FrameKinematics<7>&,
                                                         const collision::CollisionWorld<8, 16>&, double,
                                                         const CollisionAvoidanceSettings&, Eigen::Matrix<double, 7, 1>*);

template double collision_avoidance_cost<4, 2, 4, 8, 16>(const models::Planar4&, const FrameKinematics<4>&,
                                                         const collision::CollisionWorld<8, 16>&, double,
                                                         const CollisionAvoidanceSettings&, Eigen::Matrix<double, 4, 1>*);

}  // namespace pkc
