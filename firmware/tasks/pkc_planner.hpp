#pragma once
// The PKC (control/pkc/predictive_controller.hpp) as the MPC task's nullspace planner. begin()
// hands the controller the predicted state and the control in force at the plan's start; one work
// unit is one SQP iteration; plan() is the controller's plan, node 0 the applied control (the
// continuity constraint), re-stamped from trajectory time onto the executive's clock.
//
// The controller is large (sensitivities, QP workspace): the planner lives in static storage or
// is created once at init, like every other task object.

#include "control/models/panda.hpp"
#include "control/pkc/nullspace_plan.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/scenarios/panda_manipulability.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "control/trajectory/straight_line.hpp"
#include "firmware/executive/panda_runtime.hpp"
#include "firmware/tasks/mpc_task.hpp"
#include "firmware/tasks/planner.hpp"
#include "firmware/tasks/servo_task.hpp"
#include "firmware/tasks/timed_reference.hpp"

#include <cstdint>

namespace pkc::firmware {

template <typename Model, int K, pkc::IkLevel Level, LimitRows Limits, typename Objective,
          ControlCoordinates Coordinates = ControlCoordinates::joint_space>
class PkcPlanner {
public:
  static constexpr int N = Model::dof;
  static constexpr int M = Model::task_dim;
  using Controller = PredictiveController<Model, K, Level, Limits, Objective, Coordinates>;
  using Plan = NullspacePlan<N, K>;
  using Trajectory = StraightLineTrajectory<M>;

  // Keeps its own copy of the trajectory and the reference's epoch (trajectory time 0).
  PkcPlanner(const Model& model, const TimedReference<M, Trajectory>& reference, const Objective& objective,
             const PkcSettings& pkc, const PredictiveControllerSettings& settings)
      : trajectory_(*reference.trajectory), epoch_ns_(reference.epoch_ns), controller_(model, objective, pkc, settings)
  {
  }

  void begin(const MpcSnapshot<N>& snapshot, std::int64_t plan_start_ns)
  {
    plan_start_ns_ = plan_start_ns;
    const double t0 = static_cast<double>(plan_start_ns - epoch_ns_) * 1e-9;
    controller_.begin(trajectory_, t0, snapshot.state.q, snapshot.state.qd, snapshot.u_applied);
    status_ = map(controller_.status());
  }

  PlannerStatus step(int work_units)
  {
    if (status_ != PlannerStatus::running) {
      return status_;
    }
    status_ = map(controller_.step(work_units));
    if (status_ == PlannerStatus::done) {
      // The controller stamps its plan in trajectory time (t0 rounded to ns); the MPC task and the
      // servo expect the executive's time of node 0, exactly the start they asked for.
      plan_ = controller_.plan();
      plan_.start_ns = plan_start_ns_;
    }
    return status_;
  }

  [[nodiscard]] const Plan& plan() const { return plan_; }
  [[nodiscard]] const Controller& controller() const { return controller_; }

private:
  // idle means begin() did not start a solve: for the MPC task that is a failure.
  static PlannerStatus map(pkc::PlannerStatus status)
  {
    switch (status) {
    case pkc::PlannerStatus::running:
      return PlannerStatus::running;
    case pkc::PlannerStatus::done:
      return PlannerStatus::done;
    case pkc::PlannerStatus::idle:
    case pkc::PlannerStatus::failed:
      break;
    }
    return PlannerStatus::failed;
  }

  Trajectory trajectory_;
  std::int64_t epoch_ns_;
  Controller controller_;
  std::int64_t plan_start_ns_ = 0;
  PlannerStatus status_ = PlannerStatus::failed;
  Plan plan_{};
};

// The Panda with the PKC of benchmark B3 (shared/spec/benchmarks.md): velocity level, K = 15 nodes
// (T_PKC = 1.4 s at h_PKC = 0.1 s), position and velocity limit rows, l = -l_MM + 0.001 l_u. The
// servo and the MPC task are instantiated for 15-node plans.
namespace panda {

inline constexpr int kPkcNodes = 15;

using PkcObjective = WeightedObjective<kJoints, kTaskDim, kCapsules>;
using PkcPlanner = firmware::PkcPlanner<models::Panda, kPkcNodes, pkc::IkLevel::velocity, LimitRows{true, true, false},
                                        PkcObjective>;
using PkcPlan = PkcPlanner::Plan;
using PkcPlanBuffer = TripleBuffer<PkcPlan>;
using PkcServo = ServoTask<kJoints, kTaskDim, kCapsules, kPkcNodes, Trajectory>;
using PkcMpc = MpcTask<kJoints, kTaskDim, kCapsules, kPkcNodes, PkcPlanner, Trajectory>;
// The same PKC with one variable per node, the control's coordinate in the nullspace basis at each
// horizon's start (benchmark B3 measures both): the same executed motion from a controller of
// 87 kB instead of 464 kB, for targets where RAM is the constraint. Same plans, servo and buffer.
using PkcNullspacePlanner = firmware::PkcPlanner<models::Panda, kPkcNodes, pkc::IkLevel::velocity,
                                                 LimitRows{true, true, false}, PkcObjective,
                                                 ControlCoordinates::nullspace_basis>;
using PkcNullspaceMpc = MpcTask<kJoints, kTaskDim, kCapsules, kPkcNodes, PkcNullspacePlanner, Trajectory>;

inline const PkcObjective kManipulabilityObjective = scenarios::panda_manipulability::objective();

// The B3 SQP settings: at most 50 iterations, i.e. 50 work units, well inside a 100 ms major frame
// at 4 units per minor frame.
inline PredictiveControllerSettings pkc_settings()
{
  return scenarios::panda_manipulability::controller_settings(InitialGuess::shifted_previous);
}

}  // namespace panda
}  // namespace pkc::firmware
