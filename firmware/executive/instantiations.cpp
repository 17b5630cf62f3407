// Explicit instantiations of the executive, the tasks and the buffers for the Panda, so that the
// core's rules (no exceptions, no RTTI, -Werror, no heap symbols on Cortex-M7) are checked on
// real object code. No Linux header may be reached from here.

#include "firmware/executive/panda_runtime.hpp"
#include "firmware/tasks/pkc_planner.hpp"

namespace pkc::firmware {

template class TripleBuffer<panda::Plan>;
template class TripleBuffer<panda::Snapshot>;
template class ServoTask<panda::kJoints, panda::kTaskDim, panda::kCapsules, panda::kPlanNodes, panda::Trajectory>;
template class AscPlanner<panda::kJoints, panda::kTaskDim, panda::kCapsules, panda::kPlanNodes, panda::Trajectory>;
template class MpcTask<panda::kJoints, panda::kTaskDim, panda::kCapsules, panda::kPlanNodes, panda::Planner,
                       panda::Trajectory>;
template class DeterministicExecutive<panda::Servo, panda::Mpc, NullStopwatch>;
template class TripleBuffer<panda::PkcPlan>;
template class ServoTask<panda::kJoints, panda::kTaskDim, panda::kCapsules, panda::kPkcNodes, panda::Trajectory>;
template class PkcPlanner<models::Panda, panda::kPkcNodes, pkc::IkLevel::velocity, LimitRows{true, true, false},
                          panda::PkcObjective>;
template class MpcTask<panda::kJoints, panda::kTaskDim, panda::kCapsules, panda::kPkcNodes, panda::PkcPlanner,
                       panda::Trajectory>;
template class DeterministicExecutive<panda::PkcServo, panda::PkcMpc, NullStopwatch>;
template class PkcPlanner<models::Panda, panda::kPkcNodes, pkc::IkLevel::velocity, LimitRows{true, true, false},
                          panda::PkcObjective, ControlCoordinates::nullspace_basis>;
template class MpcTask<panda::kJoints, panda::kTaskDim, panda::kCapsules, panda::kPkcNodes,
                       panda::PkcNullspacePlanner, panda::Trajectory>;
template class DeterministicExecutive<panda::PkcServo, panda::PkcNullspaceMpc, NullStopwatch>;
template class EventLog<256>;
template class OverrunLog<64>;

}  // namespace pkc::firmware
