// Fault injection on the virtual clock: MPC failures lead to the documented fallback at the
// expected tick; bad joint readings and HAL faults lead to the controlled stop.
//
// Timeline with the defaults (MPC period T = 100 ms, 16 nodes at 100 ms): the plan of MPC cycle
// c is published during [c T, (c+1) T), active from (c+1) T and covers up to (c+1) T + 1.5 s.

#include "control/models/planar4.hpp"
#include "control/trajectory/straight_line.hpp"
#include "tests/firmware/panda_rig.hpp"
#include "tests/firmware/scripted_planner.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

namespace pkc::firmware {
namespace {

using ScriptedRig = test::PandaRig<test::ScriptedPlanner>;
constexpr std::int64_t kMs = 1'000'000;

std::unique_ptr<ScriptedRig> scripted(const test::PlannerScript& script, int units_per_frame = 4)
{
  test::RigOptions options;
  options.mpc_units_per_frame = units_per_frame;
  return std::make_unique<ScriptedRig>(options, script);
}

template <std::size_t C>
std::int64_t first_time(const EventLog<C>& log, EventKind kind)
{
  const Event* e = log.first(kind);
  return e == nullptr ? -1 : e->t_ns;
}

TEST(MpcFallback, FailedSolvesKeepThePreviousPlanWhileItCoversThenTheServoFallsBackToAsc)
{
  // Cycles 10.. fail: the last plan is cycle 9's, active from 1.0 s, covering up to 2.5 s.
  auto rig = scripted({10, 0xFFFFFFFF, test::PlannerFault::fail, 0});
  ASSERT_TRUE(rig->started);
  rig->executive.run_frames(2'500);
  EXPECT_EQ(rig->servo.mode(), ServoMode::plan);
  EXPECT_EQ(rig->servo.active_sequence(), 10U);
  rig->executive.run_frames(1);  // tick at 2.500 s: still covered (the last node's time)
  EXPECT_EQ(rig->servo.mode(), ServoMode::plan);
  rig->executive.run_frames(1);  // tick at 2.501 s
  EXPECT_EQ(rig->servo.mode(), ServoMode::asc);
  EXPECT_EQ(first_time(rig->servo.log(), EventKind::fallback_asc), 2'501 * kMs);
  EXPECT_EQ(rig->servo.asc_fallbacks(), 1U);
  // One failure logged per cycle 10..24; frames starting 1.1 s .. 2.5 s ran on plan 10.
  EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_failed), 15U);
  EXPECT_EQ(first_time(rig->mpc.log(), EventKind::mpc_failed) / (100 * kMs), 10);
  EXPECT_EQ(rig->mpc.previous_plan_fallbacks(), 15U);
  EXPECT_EQ(first_time(rig->mpc.log(), EventKind::fallback_previous_plan), 1'100 * kMs);
}

TEST(MpcFallback, WithoutAnyPlanForLongerThanTheStaleTimeoutTheServoStops)
{
  auto rig = scripted({10, 0xFFFFFFFF, test::PlannerFault::fail, 0});
  rig->executive.run_frames(3'001);  // ticks up to 3.000 s: 500 ms after coverage ended, not more
  EXPECT_EQ(rig->servo.mode(), ServoMode::asc);
  rig->executive.run_frames(1);      // tick at 3.001 s
  EXPECT_EQ(rig->servo.mode(), ServoMode::stopping);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::stale_plan);
  EXPECT_EQ(first_time(rig->servo.log(), EventKind::safety_stop), 3'001 * kMs);
}

// Before any plan has come, the stale timeout runs from the servo's start, not from time 0 (the
// demo's servo starts when the drives are ready).
TEST(MpcFallback, WithoutAnyPlanTheStaleTimeoutRunsFromTheServoStart)
{
  auto rig = scripted({});
  constexpr std::int64_t t0 = 37 * kMs;
  ASSERT_EQ(rig->servo.start(t0), ServoStartStatus::ok);
  for (std::int64_t t = t0; t <= t0 + 500 * kMs; t += kMs) {
    rig->servo.tick(t);
  }
  EXPECT_EQ(rig->servo.mode(), ServoMode::asc);
  rig->servo.tick(t0 + 501 * kMs);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::stale_plan);
}

// The servo checks a plan itself when it takes it, not only when it becomes active: a plan with a
// NaN control stops the arm in the tick that finds it, even if it would start later.
TEST(SafetyMonitor, APlanWithANanControlStopsTheArmInTheTickThatTakesIt)
{
  auto rig = scripted({});
  ASSERT_TRUE(rig->started);
  rig->servo.tick(0);
  panda::Plan plan;
  plan.start_ns = 100 * kMs;
  plan.node_count = 16;
  plan.u[5](1) = std::numeric_limits<double>::quiet_NaN();
  rig->plans.write(plan);
  rig->servo.tick(kMs);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::non_finite);
  EXPECT_EQ(first_time(rig->servo.log(), EventKind::safety_stop), kMs);
}

TEST(MpcFallback, AFewFailedSolvesAreBridgedByThePreviousPlanWithoutAsc)
{
  auto rig = scripted({10, 12, test::PlannerFault::fail, 0});
  rig->executive.run_frames(1'350);
  EXPECT_EQ(rig->servo.active_sequence(), 10U);  // cycles 10..12 produced nothing
  rig->executive.run_frames(100);                // through the tick at 1.4 s: cycle 13's plan
  EXPECT_EQ(rig->servo.active_sequence(), 11U);
  EXPECT_EQ(rig->servo.active_start_ns(), 1'400 * kMs);
  EXPECT_EQ(rig->servo.asc_fallbacks(), 0U);
  EXPECT_EQ(rig->mpc.previous_plan_fallbacks(), 3U);
}

// A non-finite control, a node spacing of zero (the servo divides by it) and more nodes than the
// plan holds (the servo would read past its controls) never reach the servo: the MPC task drops
// the plan and counts it, and the previous plan bridges its frame.
TEST(MpcFallback, AnInvalidPlanIsRejectedNeverReachesTheServoAndIsCounted)
{
  for (const test::PlannerFault fault :
       {test::PlannerFault::non_finite, test::PlannerFault::zero_spacing, test::PlannerFault::too_many_nodes}) {
    const int which = static_cast<int>(fault);
    auto rig = scripted({5, 5, fault, 0});
    for (int f = 0; f < 1'000; ++f) {
      rig->executive.run_frames(1);
      for (const hal::JointTarget& t : rig->arm.last_targets()) {
        ASSERT_TRUE(std::isfinite(t.position) && std::isfinite(t.velocity)) << "fault " << which << ", frame " << f;
      }
      ASSERT_TRUE(rig->servo.applied_u().allFinite()) << "fault " << which << ", frame " << f;
    }
    EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_invalid_plan), 1U) << which;
    EXPECT_EQ(first_time(rig->mpc.log(), EventKind::fallback_previous_plan), 600 * kMs) << which;
    EXPECT_EQ(rig->mpc.plans_published(), 9U) << which;  // cycles 0..9 except 5
    EXPECT_EQ(rig->servo.mode(), ServoMode::plan) << which;
    EXPECT_EQ(rig->servo.stop_reason(), StopReason::none) << which;
  }
}

// A job that runs across a stop and restart publishes a plan predicted from the motion the stop
// ended. Cycle 2 (released at 0.2 s) needs 10 + 200 stalled + 16 units, 57 frames at 4 per frame:
// it publishes at about 0.257 s, after the servo has stopped (from 0.21 s) and restarted. The
// servo drops that plan and runs on the ASC law; the next job predicts that, bit for bit.
TEST(MpcFallback, APlanPredictedBeforeAStopIsNotTakenAfterTheRestart)
{
  auto rig = scripted({2, 2, test::PlannerFault::stall, 200});
  rig->executive.run_frames(210);
  rig->servo.request_stop(StopReason::overrun);
  while (rig->servo.mode() != ServoMode::stopped && rig->executive.now_ns() < 250 * kMs) {
    rig->executive.run_frames(1);
  }
  ASSERT_EQ(rig->servo.mode(), ServoMode::stopped);
  ASSERT_EQ(rig->mpc.plans_published(), 2U);  // cycle 2's plan is not out yet
  ASSERT_EQ(rig->servo.start(rig->executive.now_ns()), ServoStartStatus::ok);
  while (rig->executive.now_ns() < 300 * kMs) {
    rig->executive.run_frames(1);
  }
  EXPECT_EQ(rig->mpc.plans_published(), 3U);
  EXPECT_EQ(rig->servo.log().total(EventKind::plan_of_earlier_epoch), 1U);
  while (rig->executive.now_ns() < 399 * kMs) {
    rig->executive.run_frames(1);
  }
  EXPECT_EQ(rig->servo.active_sequence(), 0U);
  EXPECT_EQ(rig->servo.mode(), ServoMode::asc);
  rig->executive.run_frames(1);  // the tick at 399 ms commands the state for 400 ms
  const MpcSnapshot<7>& predicted = rig->mpc.last_prediction();
  ASSERT_EQ(predicted.t_ns, 400 * kMs);
  EXPECT_EQ(std::memcmp(predicted.state.q.data(), rig->servo.command().q.data(), sizeof(double) * 7), 0);
  EXPECT_EQ(std::memcmp(predicted.state.qd.data(), rig->servo.command().qd.data(), sizeof(double) * 7), 0);
}

TEST(MpcOverrun, AJobPastItsDeadlineIsAMissItsReleaseIsSkippedAndItsLatePlanDiscarded)
{
  // Cycle 5 (released at 0.5 s, deadline 0.6 s) needs 10 prediction units + 200 stalled + 16
  // planning units = 226 units; at 2 units per frame that is 113 frames: it completes in the
  // slice of frame 612, ending at 0.613 s, 13 ms late.
  auto rig = scripted({5, 5, test::PlannerFault::stall, 200}, 2);
  rig->executive.run_frames(1'000);
  EXPECT_EQ(rig->mpc.deadline_misses(), 1U);
  EXPECT_EQ(first_time(rig->mpc.log(), EventKind::mpc_deadline_miss), 600 * kMs);
  EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_release_skipped), 1U);
  ASSERT_EQ(rig->mpc.overruns().total(), 1U);
  EXPECT_EQ(rig->mpc.overruns()[0].task, TaskId::mpc);
  EXPECT_EQ(rig->mpc.overruns()[0].frame, 5);
  EXPECT_EQ(rig->mpc.overruns()[0].by_ns, 13 * kMs);
  EXPECT_FALSE(rig->mpc.overruns()[0].aborted);
  // Cycles 5 (late) and 6 (skipped) published nothing; frames at 0.6 s and 0.7 s ran on cycle 4's plan.
  EXPECT_EQ(rig->mpc.previous_plan_fallbacks(), 2U);
  EXPECT_EQ(rig->mpc.plans_published(), 8U);
  EXPECT_EQ(rig->servo.asc_fallbacks(), 0U);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::none);
}

TEST(MpcOverrun, AJobStillRunningAMajorFrameAfterItsDeadlineIsAbortedAndTheNextJobStarts)
{
  auto rig = scripted({5, 5, test::PlannerFault::stall, 1'000}, 4);
  rig->executive.run_frames(1'000);
  ASSERT_EQ(rig->mpc.overruns().total(), 1U);
  EXPECT_TRUE(rig->mpc.overruns()[0].aborted);
  EXPECT_EQ(rig->mpc.overruns()[0].frame, 5);
  EXPECT_EQ(rig->mpc.overruns()[0].by_ns, 100 * kMs);
  EXPECT_EQ(first_time(rig->mpc.log(), EventKind::mpc_aborted), 700 * kMs);
  EXPECT_EQ(rig->mpc.plans_published(), 8U);  // cycle 7's job ran from the abort on
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::none);
  EXPECT_EQ(rig->executive.stats().mpc_cycle.count(), 9U);  // the 8 completed jobs and the aborted one
}

// A job aborted at a release that finds the servo stopping still counts as a cycle of its own.
TEST(MpcOverrun, AJobAbortedWhenTheServoHasStoppedIsCountedWithItsTime)
{
  auto rig = scripted({5, 5, test::PlannerFault::stall, 1'000}, 4);
  rig->executive.run_frames(650);
  rig->servo.request_stop(StopReason::overrun);
  rig->executive.run_frames(350);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::overrun);
  EXPECT_EQ(first_time(rig->mpc.log(), EventKind::mpc_aborted), 700 * kMs);
  EXPECT_EQ(rig->mpc.plans_published(), 5U);
  EXPECT_EQ(rig->executive.stats().mpc_cycle.count(), 6U);  // the 5 completed jobs and the aborted one
}

// The Linux backend reads the clock only between slices, so a job can complete after its deadline
// before the next release has looked: that is a miss too, and its plan (valid from a time already
// past) is never published.
TEST(MpcOverrun, AJobDoneAfterItsDeadlineBeforeAnyReleaseIsAMissAndItsPlanIsDiscarded)
{
  auto rig = scripted({});
  ASSERT_TRUE(rig->started);
  rig->servo.tick(0);
  ASSERT_EQ(rig->mpc.release(0), MpcRelease::started);
  while (rig->mpc.busy()) {
    rig->mpc.step(1'000, [] { return 100 * kMs + 1; });
  }
  EXPECT_EQ(rig->mpc.plans_published(), 0U);
  EXPECT_EQ(rig->mpc.deadline_misses(), 1U);
  ASSERT_EQ(rig->mpc.overruns().total(), 1U);
  EXPECT_EQ(rig->mpc.overruns()[0].by_ns, 1);
  EXPECT_FALSE(rig->mpc.overruns()[0].aborted);
  for (std::int64_t t = kMs; t <= 100 * kMs; t += kMs) {
    rig->servo.tick(t);
  }
  ASSERT_EQ(rig->mpc.release(100 * kMs), MpcRelease::started);
  while (rig->mpc.busy()) {
    rig->mpc.step(1'000, [] { return 200 * kMs; });  // done exactly at its deadline: on time
  }
  EXPECT_EQ(rig->mpc.plans_published(), 1U);
  EXPECT_EQ(rig->mpc.deadline_misses(), 1U);
}

TEST(MpcSnapshot, IsReadyOnceTheServoTickOfThatTimeHasRun)
{
  auto rig = scripted({});
  ASSERT_TRUE(rig->started);
  rig->servo.tick(0);
  EXPECT_TRUE(rig->mpc.snapshot_ready(0));
  EXPECT_FALSE(rig->mpc.snapshot_ready(kMs));
  rig->servo.tick(kMs);
  EXPECT_TRUE(rig->mpc.snapshot_ready(kMs));
}

// The stop decelerates every joint within its acceleration and jerk limits, then holds; the
// targets stay finite. The stops here happen mid-trajectory, far from the position limits, where
// nothing overrides the jerk limit.
void expect_controlled_stop(test::PandaRig<>& rig, StopReason reason, std::int64_t stop_tick_ns)
{
  EXPECT_EQ(rig.servo.stop_reason(), reason);
  EXPECT_EQ(first_time(rig.servo.log(), EventKind::safety_stop), stop_tick_ns);
  const models::Panda& model = test::panda_model();
  constexpr double h = 1e-3;
  auto previous = rig.arm.last_targets();
  std::array<double, 7> previous_qdd{};
  for (std::size_t i = 0; i < 7; ++i) {
    previous_qdd[i] = rig.servo.command().qdd(static_cast<int>(i));
  }
  for (int f = 0; f < 500; ++f) {
    rig.executive.run_frames(1);
    const auto& now = rig.arm.last_targets();
    for (std::size_t i = 0; i < 7; ++i) {
      ASSERT_TRUE(std::isfinite(now[i].position) && std::isfinite(now[i].velocity));
      const double qdd = (now[i].velocity - previous[i].velocity) / h;
      // 1e-9: rounding of the velocity differences divided by h
      ASSERT_LE(std::abs(qdd), model.qdd_max[i] + 1e-9) << "frame " << f << " joint " << i;
      ASSERT_LE(std::abs(qdd - previous_qdd[i]), model.qddd_max[i] * h + 1e-6) << "frame " << f << " joint " << i;
      previous_qdd[i] = qdd;
    }
    previous = now;
  }
  EXPECT_EQ(rig.servo.mode(), ServoMode::stopped);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(previous[i].velocity, 0.0);
  }
  rig.executive.run_frames(10);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(rig.arm.last_targets()[i].position, previous[i].position) << "holds";
  }
}

TEST(SafetyMonitor, AJointReadingOutsideItsLimitTriggersTheControlledStop)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  rig->executive.run_frames(2'000);  // moving fast mid-trajectory
  rig->arm.set_reading_offset(3, 3.0);  // joint 4 reads above q_max = -0.0698
  rig->executive.run_frames(1);
  EXPECT_EQ(rig->servo.mode(), ServoMode::stopping);
  expect_controlled_stop(*rig, StopReason::joint_out_of_limits, 2'000 * kMs);
}

// A drive running away (here joint 2 read at 1.2 qd_max) trips the monitor in the tick it is seen,
// long before its position is 0.05 rad off the command.
TEST(SafetyMonitor, AMeasuredJointSpeedAboveItsLimitTriggersTheControlledStop)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  rig->executive.run_frames(2'000);
  rig->arm.set_velocity_reading_offset(1, 1.2 * test::panda_model().qd_max[1]);
  rig->executive.run_frames(1);
  EXPECT_EQ(rig->servo.mode(), ServoMode::stopping);
  expect_controlled_stop(*rig, StopReason::overspeed, 2'000 * kMs);
}

TEST(SafetyMonitor, ANanJointReadingTriggersTheControlledStopAndNoNanReachesTheHal)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  rig->executive.run_frames(2'000);
  rig->arm.set_reading_offset(1, std::numeric_limits<double>::quiet_NaN());
  rig->executive.run_frames(1);
  expect_controlled_stop(*rig, StopReason::non_finite, 2'000 * kMs);
}

// planar4 stretched out (q = 0) has J J^T singular: the servo must not step the IK with the J# of
// an earlier configuration (or none at all), but stop.
TEST(SafetyMonitor, ASingularConfigurationTriggersTheControlledStop)
{
  constexpr models::Planar4 planar = models::planar4();
  using Line = StraightLineTrajectory<2>;
  using Servo = ServoTask<4, 2, 4, 4, Line>;
  TaskPose start;
  start.position = Eigen::Vector3d(1.30, 0.0, 0.0);
  const Line line(start, Eigen::Vector3d(1.0, 0.3, 0.0), 2.0);
  test::IdealArm<4> arm({0.0, 0.0, 0.0, 0.0});
  TripleBuffer<Servo::Plan> plans;
  TripleBuffer<Servo::Snapshot> snapshots;
  ServoSettings settings;
  settings.expect_plans = false;
  auto servo = std::make_unique<Servo>(planar, TimedReference<2, Line>{&line, 0}, settings, arm, plans, snapshots);
  ASSERT_EQ(servo->start(0), ServoStartStatus::ok);
  servo->tick(0);
  EXPECT_EQ(servo->stop_reason(), StopReason::singular);
  ASSERT_EQ(arm.writes(), 1U);  // the stop's hold was sent: the arm's initial targets are zero too
  for (const hal::JointTarget& target : arm.last_targets()) {
    EXPECT_EQ(target.position, 0.0);
    EXPECT_EQ(target.velocity, 0.0);
  }
}

TEST(SafetyMonitor, AFollowingErrorAboveTheThresholdTriggersTheControlledStop)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  rig->executive.run_frames(1'500);
  rig->arm.set_reading_offset(0, 0.04);  // below the 0.05 rad threshold: no stop
  rig->executive.run_frames(10);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::none);
  rig->arm.set_reading_offset(0, 0.06);
  rig->executive.run_frames(1);
  expect_controlled_stop(*rig, StopReason::following_error, 1'510 * kMs);
}

TEST(SafetyMonitor, AHalFaultTriggersTheControlledStop)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  rig->executive.run_frames(3'000);
  rig->arm.set_fault(5);
  rig->executive.run_frames(1);
  expect_controlled_stop(*rig, StopReason::hal_fault, 3'000 * kMs);
}

}  // namespace
}  // namespace pkc::firmware
