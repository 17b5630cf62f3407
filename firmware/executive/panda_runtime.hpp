#pragma once
// The firmware's task types for the Franka Panda (7 joints, 6-D task, 6 capsules) with 16-node
// plans (T_PKC = 1.5 s at h_PKC = 0.1 s) on a straight-line task trajectory: what the demo and
// the tests run, and what instantiations.cpp compiles under the core's rules.

#include "control/models/panda.hpp"
#include "control/trajectory/straight_line.hpp"
#include "firmware/executive/deterministic_executive.hpp"
#include "firmware/tasks/asc_planner.hpp"
#include "firmware/tasks/mpc_task.hpp"
#include "firmware/tasks/servo_task.hpp"

namespace pkc::firmware::panda {

inline constexpr int kJoints = 7;
inline constexpr int kTaskDim = 6;
inline constexpr int kCapsules = 6;
inline constexpr int kPlanNodes = 16;

using Trajectory = StraightLineTrajectory<kTaskDim>;
using Reference = TimedReference<kTaskDim, Trajectory>;
using Plan = NullspacePlan<kJoints, kPlanNodes>;
using Snapshot = StateSnapshot<kJoints>;
using PlanBuffer = TripleBuffer<Plan>;
using SnapshotBuffer = TripleBuffer<Snapshot>;
using Servo = ServoTask<kJoints, kTaskDim, kCapsules, kPlanNodes, Trajectory>;
using Planner = AscPlanner<kJoints, kTaskDim, kCapsules, kPlanNodes, Trajectory>;
using Mpc = MpcTask<kJoints, kTaskDim, kCapsules, kPlanNodes, Planner, Trajectory>;

}  // namespace pkc::firmware::panda
