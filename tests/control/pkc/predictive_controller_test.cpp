// The PKC in MPC mode on benchmark B3 (panda-manipulability): behaviour, continuity between
// horizons and determinism. Timing is the benchmark's business, not this test's.

#include "control/pkc/executed_motion.hpp"
#include "control/pkc/receding_horizon.hpp"
#include "control/scenarios/panda_manipulability.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

namespace pkc {
namespace {

constexpr auto panda = models::panda();
using Vec7 = Eigen::Matrix<double, 7, 1>;
namespace b3 = scenarios::panda_manipulability;
using Objective = b3::Objective;
using Controller = b3::Controller;
using Motion = ExecutedMotion<models::Panda, IkLevel::velocity, Objective>;

const Objective kB3Cost = b3::objective();

PredictiveControllerSettings b3_settings(InitialGuess guess) { return b3::controller_settings(guess); }

struct B3Run {
  double m0 = 0.0;
  double m_min = 0.0;
  double max_task_error = 0.0;
  double max_speed_ratio = 0.0;  // max |qd_i| / qd_max_i
  RecedingHorizonStats stats;
  std::vector<double> trace;     // q at every servo step, flattened
  int continuity_violations = 0;
};

template <typename PkcController = Controller>
B3Run run_b3(InitialGuess guess)
{
  auto controller = std::make_unique<PkcController>(panda, kB3Cost, PkcSettings{}, b3_settings(guess));
  Motion motion(panda, kB3Cost, PkcSettings{}, b3::start(), 1e-3);
  const StraightLineTrajectory<6> line = b3::trajectory();
  B3Run run;
  run.m0 = motion.evaluation().pinv.manipulability;
  run.m_min = run.m0;
  NullspacePlan<7, 15> previous{};
  auto solve_hook = [&](int, auto&& solve) {
    const PlannerStatus status = solve();
    if (status == PlannerStatus::done && previous.node_count > 0) {
      const auto& plan = controller->plan();
      if (interpolate(previous, plan.start_ns) != plan.u[0]) {
        ++run.continuity_violations;
      }
    }
    if (status == PlannerStatus::done) {
      previous = controller->plan();
    }
    return status;
  };
  auto step_hook = [&](const Motion& m) {
    run.m_min = std::min(run.m_min, m.evaluation().pinv.manipulability);
    const auto ref = line.at(m.time());
    run.max_task_error = std::max(run.max_task_error, task_error<6>(ref.pose, m.evaluation().pose).norm());
    for (int i = 0; i < 7; ++i) {
      run.max_speed_ratio = std::max(run.max_speed_ratio, std::abs(m.qd()(i)) / panda.qd_max[static_cast<std::size_t>(i)]);
      run.trace.push_back(m.q()(i));
    }
  };
  run.stats = run_receding_horizon(*controller, motion, line, 6.0, 1e-3, 100, solve_hook, step_hook);
  return run;
}

// Largest difference of any joint at any servo step between two runs' executed motions.
double max_joint_deviation(const B3Run& a, const B3Run& b)
{
  EXPECT_EQ(a.trace.size(), b.trace.size());
  double deviation = 0.0;
  for (std::size_t i = 0; i < std::min(a.trace.size(), b.trace.size()); ++i) {
    deviation = std::max(deviation, std::abs(a.trace[i] - b.trace[i]));
  }
  return deviation;
}

TEST(PredictiveControllerB3, KeepsManipulabilityFarAboveRmrcAndAsc)
{
  const B3Run run = run_b3(InitialGuess::shifted_previous);
  EXPECT_EQ(run.stats.cycles, 60);
  EXPECT_EQ(run.stats.failed_solves, 0);
  // benchmarks.md: RMRC 22.8 %, ASC (k = 50) 40.9 %, independent PKC implementation 55.9 % of m0.
  EXPECT_GT(run.m_min / run.m0, 0.50);
  EXPECT_LT(run.max_task_error, 2e-3);   // the task is still tracked exactly (drift-compensated)
  EXPECT_LE(run.max_speed_ratio, 1.0 + 1e-3);  // velocity limits hold at the nodes; tiny overshoot between
}

TEST(PredictiveControllerB3, AscInitialGuessReachesTheSameMotion)
{
  const B3Run shifted = run_b3(InitialGuess::shifted_previous);
  const B3Run asc = run_b3(InitialGuess::asc);
  EXPECT_EQ(asc.stats.failed_solves, 0);
  EXPECT_NEAR(asc.m_min / asc.m0, shifted.m_min / shifted.m0, 0.01);
  // Measured 1.5e-3 rad: the two guesses reach the same optimum of every horizon to the SQP's
  // tolerance; a different local optimum would part by tenths of a radian.
  EXPECT_LT(max_joint_deviation(asc, shifted), 1e-2);
}

// One variable per node instead of seven: the restriction to the nullspace at each horizon's
// start costs nothing measurable in the executed motion (benchmark B3 times both).
TEST(PredictiveControllerB3, InNullspaceCoordinatesExecutesTheSameMotion)
{
  const B3Run joint_space = run_b3(InitialGuess::shifted_previous);
  const B3Run nullspace = run_b3<b3::NullspaceController>(InitialGuess::shifted_previous);
  EXPECT_EQ(nullspace.stats.failed_solves, 0);
  EXPECT_EQ(nullspace.continuity_violations, 0);
  EXPECT_NEAR(nullspace.m_min / nullspace.m0, joint_space.m_min / joint_space.m0, 1e-3);
  EXPECT_LT(max_joint_deviation(nullspace, joint_space), 1e-2);  // measured 1.7e-3 rad
  EXPECT_LT(nullspace.max_task_error, 2e-3);
  EXPECT_LE(nullspace.max_speed_ratio, 1.0 + 1e-3);
}

// The receding-horizon protocol with a scripted controller: its first solves fail, and the plan
// it holds is one of an earlier run (u = 5 from t = 0), as a controller object reused for a
// second motion has.
struct ScriptedController {
  using Vec = Eigen::Matrix<double, 1, 1>;
  struct Trajectory {
    [[nodiscard]] int at(double) const { return 0; }
  };
  NullspacePlan<1, 2> held{};
  int failing_solves = 0;
  PlannerStatus solve(const Trajectory&, double t0, const Vec&, const Vec&, const Vec&)
  {
    if (failing_solves > 0) {
      --failing_solves;
      return PlannerStatus::failed;
    }
    held.start_ns = std::llround(t0 * 1e9);
    held.u = {Vec::Constant(1.0), Vec::Constant(1.0)};
    return PlannerStatus::done;
  }
  [[nodiscard]] const NullspacePlan<1, 2>& plan() const { return held; }
};

struct RecordingMotion {
  using Vec = ScriptedController::Vec;
  double u_applied = 0.0;
  [[nodiscard]] Vec q() const { return Vec::Zero(); }
  [[nodiscard]] Vec qd() const { return Vec::Zero(); }
  bool step(int, const Vec& u)
  {
    u_applied = u(0);
    return true;
  }
};

// A failed first horizon is a failed solve like any other, and until a plan is solved the motion
// runs RMRC (u = 0), not a plan the controller kept from another motion.
TEST(RecedingHorizon, AFailedFirstHorizonIsCountedAndRunsNoStalePlan)
{
  ScriptedController controller;
  controller.held.node_count = 2;
  controller.held.u = {ScriptedController::Vec::Constant(5.0), ScriptedController::Vec::Constant(5.0)};
  controller.failing_solves = 1;
  RecordingMotion motion;
  std::vector<double> applied;
  const auto stats = run_receding_horizon(
      controller, motion, ScriptedController::Trajectory{}, 0.3, 0.01, 10, [](int, auto&& solve) { return solve(); },
      [&](const RecordingMotion& m) { applied.push_back(m.u_applied); });
  EXPECT_EQ(stats.cycles, 3);
  EXPECT_EQ(stats.failed_solves, 1);
  ASSERT_EQ(applied.size(), 30u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(applied[i], 0.0) << "servo step " << i;
  }
  for (std::size_t i = 10; i < 30; ++i) {
    EXPECT_EQ(applied[i], 1.0) << "servo step " << i;
  }
}

// A horizon that fails before its solve (no nullspace basis at a non-finite start) reports no
// solve, not the counters and status of the horizon before it.
TEST(PredictiveController, AHorizonWithoutANullspaceBasisReportsNoSolve)
{
  const StraightLineTrajectory<6> line = b3::trajectory();
  auto controller =
      std::make_unique<b3::NullspaceController>(panda, kB3Cost, PkcSettings{}, b3_settings(InitialGuess::asc));
  ASSERT_EQ(controller->solve(line, 0.0, b3::start(), Vec7::Zero(), Vec7::Zero()), PlannerStatus::done);
  ASSERT_GT(controller->report().iterations, 0);
  const Vec7 nan = Vec7::Constant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(controller->solve(line, 0.1, nan, Vec7::Zero(), Vec7::Zero()), PlannerStatus::failed);
  EXPECT_EQ(controller->report().iterations, 0);
  EXPECT_EQ(controller->report().function_evaluations, 0);
  EXPECT_EQ(controller->solver_status(), optim::SolveStatus::not_started);
}

// A horizon whose solve fails at its start (the rollout from a non-finite state) reports that
// solve's status, not running.
TEST(PredictiveController, AHorizonWhoseSolveFailsAtItsStartReportsThatSolve)
{
  const StraightLineTrajectory<6> line = b3::trajectory();
  auto controller = std::make_unique<Controller>(panda, kB3Cost, PkcSettings{}, b3_settings(InitialGuess::asc));
  const Vec7 nan = Vec7::Constant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(controller->solve(line, 0.0, nan, Vec7::Zero(), Vec7::Zero()), PlannerStatus::failed);
  EXPECT_EQ(controller->solver_status(), optim::SolveStatus::non_finite);
  EXPECT_EQ(controller->report().function_evaluations, 1);
}

// A horizon whose first step, fixed by the applied control, ends beyond a joint limit (as when
// the executed motion runs a little past a bound the last plan held active) still gets a plan:
// that step's rows, which no variable can change, are not constraints of the horizon.
TEST(PredictiveController, AFirstStepBeyondAJointLimitStillGivesAPlan)
{
  ChainEvaluation<7, 6> e;
  Vec7 q0 = b3::start();
  ASSERT_NE(evaluate_chain(panda, q0, PseudoInverseSettings{}, Derivatives::none, e), PseudoInverseStatus::singular);
  int joint = 0;
  e.pinv.nullspace.diagonal().maxCoeff(&joint);
  q0(joint) = panda.q_max[static_cast<std::size_t>(joint)] - 1e-3;
  ASSERT_NE(evaluate_chain(panda, q0, PseudoInverseSettings{}, Derivatives::none, e), PseudoInverseStatus::singular);
  const StraightLineTrajectory<6> line(e.pose, b3::goal(), b3::duration);
  // N u moves the joint outwards at 1 rad/s: q_1 ends 0.1 rad beyond its limit.
  const Vec7 u_applied = Vec7::Unit(joint) / e.pinv.nullspace(joint, joint);
  const Vec7 qd1 = velocity_ik(e, line.at(0.0), u_applied, IkGains{});
  ASSERT_GT(q0(joint) + 0.1 * qd1(joint), panda.q_max[static_cast<std::size_t>(joint)] + 0.05);
  auto controller = std::make_unique<Controller>(panda, kB3Cost, PkcSettings{}, b3_settings(InitialGuess::asc));
  EXPECT_EQ(controller->solve(line, 0.0, q0, qd1, u_applied), PlannerStatus::done);
  EXPECT_EQ(controller->solver_status(), optim::SolveStatus::converged);
}

TEST(PredictiveControllerB3, FirstControlOfEveryHorizonContinuesTheAppliedOne)
{
  const B3Run run = run_b3(InitialGuess::shifted_previous);
  EXPECT_EQ(run.continuity_violations, 0);
}

TEST(PredictiveControllerB3, IsBitForBitDeterministic)
{
  const B3Run a = run_b3(InitialGuess::shifted_previous);
  const B3Run b = run_b3(InitialGuess::shifted_previous);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  EXPECT_EQ(a.trace, b.trace);
}

TEST(PredictiveController, SlicedSolveEqualsOneCallSolve)
{
  const Vec7 q0 = b3::start();
  const StraightLineTrajectory<6> line = b3::trajectory();
  auto whole = std::make_unique<Controller>(panda, kB3Cost, PkcSettings{}, b3_settings(InitialGuess::asc));
  auto sliced = std::make_unique<Controller>(panda, kB3Cost, PkcSettings{}, b3_settings(InitialGuess::asc));
  ASSERT_EQ(whole->solve(line, 3.0, q0, Vec7::Zero(), Vec7::Zero()), PlannerStatus::done);
  sliced->begin(line, 3.0, q0, Vec7::Zero(), Vec7::Zero());
  int slices = 0;
  while (sliced->step(1) == PlannerStatus::running) {
    ++slices;
  }
  EXPECT_GT(slices, 0);
  ASSERT_EQ(sliced->status(), PlannerStatus::done);
  for (int k = 0; k < 15; ++k) {
    EXPECT_EQ(whole->plan().u[static_cast<std::size_t>(k)], sliced->plan().u[static_cast<std::size_t>(k)]);
  }
}

// After a failed cycle the next horizon starts two nodes after the last solved one: the shifted
// guess must take the old solution from two nodes on, and a solution the horizon has outrun is no
// guess at all.
TEST(PredictiveController, TheShiftedGuessSkipsTheNodesOfACycleWithoutASolution)
{
  const Vec7 q0 = b3::start();
  const StraightLineTrajectory<6> line = b3::trajectory();
  auto controller = std::make_unique<Controller>(panda, kB3Cost, PkcSettings{}, b3_settings(InitialGuess::shifted_previous));
  ASSERT_EQ(controller->solve(line, 3.0, q0, Vec7::Zero(), Vec7::Zero()), PlannerStatus::done);
  const NullspacePlan<7, 15> solved = controller->plan();
  controller->begin(line, 3.2, q0, Vec7::Zero(), solved.u[2]);
  ASSERT_EQ(controller->guess_used(), InitialGuess::shifted_previous);
  for (int k = 1; k < 15; ++k) {
    const int old_node = std::min(k + 2, 14);
    EXPECT_EQ(Vec7(controller->initial_guess().segment<7>((k - 1) * 7)), solved.u[static_cast<std::size_t>(old_node)])
        << "node " << k;
  }
  // Horizon starts in floating point: 3.3 - 3.0 is 2.9999999999999982 periods, which is three
  // nodes (rounded, not truncated to two).
  controller->begin(line, 3.3, q0, Vec7::Zero(), solved.u[3]);
  ASSERT_EQ(controller->guess_used(), InitialGuess::shifted_previous);
  for (int k = 1; k < 15; ++k) {
    const int old_node = std::min(k + 3, 14);
    EXPECT_EQ(Vec7(controller->initial_guess().segment<7>((k - 1) * 7)), solved.u[static_cast<std::size_t>(old_node)])
        << "node " << k;
  }
  controller->begin(line, 3.0 + 1.4, q0, Vec7::Zero(), solved.u[14]);  // 14 nodes on: nothing left to shift
  EXPECT_EQ(controller->guess_used(), InitialGuess::asc);
}

}  // namespace
}  // namespace pkc
