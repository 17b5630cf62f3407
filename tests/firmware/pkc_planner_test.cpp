// The PKC as the MPC task's planner on the deterministic executive (virtual clock), on the
// panda-manipulability scenario (shared/spec/scenarios.md) with an IdealArm: what it achieves,
// when its plans take over, and that the run is bit-exact, independent of the slice size and
// free of heap allocations after init.

#include "firmware/executive/deterministic_executive.hpp"
#include "firmware/runtime/steady_stopwatch.hpp"
#include "firmware/tasks/pkc_planner.hpp"
#include "tests/firmware/bit_identical.hpp"
#include "tests/firmware/ideal_arm.hpp"
#include "tests/firmware/panda_rig.hpp"
#include "tests/support/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

namespace pkc::firmware {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kPeriod = 100 * kMs;

struct PkcRigOptions {
  int mpc_units_per_frame = 4;
  std::int64_t t0_ns = 0;  // executive start and trajectory epoch (the demo's is the drives' ready time)
};

// Servo, PKC planner and MPC task for 15-node plans, built once (heap allowed here, at init).
template <typename Planner = panda::PkcPlanner, typename Mpc = panda::PkcMpc>
struct PkcRig {
  using Executive = DeterministicExecutive<panda::PkcServo, Mpc, SteadyStopwatch>;

  explicit PkcRig(const PkcRigOptions& o = {})
      : trajectory(test::manipulability_trajectory()),
        reference{&trajectory, o.t0_ns},
        arm(test::comfort_pose()),
        servo(test::panda_model(), reference, servo_settings(), arm, plans, snapshots),
        planner(test::panda_model(), reference, panda::kManipulabilityObjective, PkcSettings{}, panda::pkc_settings()),
        mpc(test::panda_model(), reference, servo_settings(), MpcTaskSettings{kPeriod, 10}, planner, plans, snapshots),
        executive(default_schedule(kPeriod, o.mpc_units_per_frame), servo, &mpc, stopwatch, o.t0_ns)
  {
    started = servo.start(o.t0_ns) == ServoStartStatus::ok;
  }

  static ServoSettings servo_settings()
  {
    ServoSettings s;
    s.fallback = manipulability_asc(50.0);
    s.expect_plans = true;
    return s;
  }

  panda::Trajectory trajectory;
  panda::Reference reference;
  test::IdealArm<7> arm;
  panda::PkcPlanBuffer plans;
  panda::SnapshotBuffer snapshots;
  panda::PkcServo servo;
  Planner planner;
  Mpc mpc;
  SteadyStopwatch stopwatch;
  Executive executive;
  bool started = false;
};

struct PkcRun {
  double m0 = 0.0;
  double m_min = 0.0;
  std::vector<double> targets;       // position, velocity per joint per tick
  std::vector<panda::PkcPlan> plans;  // every published plan, in order
};

template <typename Rig = PkcRig<>>
PkcRun run(const PkcRigOptions& options, int frames)
{
  auto rig = std::make_unique<Rig>(options);
  EXPECT_TRUE(rig->started);
  PkcRun r;
  r.targets.reserve(static_cast<std::size_t>(frames) * 14);
  std::uint32_t seen = 0;
  for (int f = 0; f < frames; ++f) {
    rig->executive.run_frames(1);
    const double m = rig->servo.manipulability();
    r.m0 = f == 0 ? m : r.m0;
    r.m_min = f == 0 ? m : std::min(r.m_min, m);
    for (const hal::JointTarget& t : rig->arm.last_targets()) {
      r.targets.push_back(t.position);
      r.targets.push_back(t.velocity);
    }
    if (rig->mpc.plans_published() != seen) {
      seen = rig->mpc.plans_published();
      r.plans.push_back(rig->mpc.last_published());
    }
  }
  return r;
}


static_assert(NullspacePlanner<panda::PkcPlanner, 7, panda::kPkcNodes>);
static_assert(NullspacePlanner<panda::PkcNullspacePlanner, 7, panda::kPkcNodes>);

TEST(PkcPlanner, KeepsManipulabilityAboveHalfOfTheStartOnTheDeterministicExecutive)
{
  auto rig = std::make_unique<PkcRig<>>();
  ASSERT_TRUE(rig->started);
  double m0 = 0.0;
  double m_min = 1e9;
  for (int f = 0; f < 6'000; ++f) {
    rig->executive.run_frames(1);
    m0 = f == 0 ? rig->servo.manipulability() : m0;
    m_min = std::min(m_min, rig->servo.manipulability());
  }
  // shared/spec/benchmarks.md, B3: PKC reference 55.9 % of m0, ASC 40.9 %, RMRC 22.8 %. The bound
  // is the controller's own B3 test's, clearly above ASC; the firmware's first 100 ms run on the ASC
  // fallback (the first plan starts at T), yet the run meets the independent implementation's
  // figure to within 0.5 percentage points (the spec quotes three digits).
  EXPECT_NEAR(m0, 0.0802, 5e-5);
  EXPECT_GT(m_min / m0, 0.50);
  EXPECT_NEAR(m_min / m0, 0.559, 0.005);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::none);
  EXPECT_EQ(rig->mpc.plans_published(), 60U);
  EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_failed), 0U);
  EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_invalid_plan), 0U);
  EXPECT_EQ(rig->mpc.deadline_misses(), 0U);
  EXPECT_EQ(rig->mpc.previous_plan_fallbacks(), 0U);
  EXPECT_EQ(rig->servo.asc_fallbacks(), 0U);
  EXPECT_EQ(rig->mpc.overruns().total(), 0U);  // MPC lateness is virtual time; servo wall time is not judged here
}

// The plan published during major frame k is the one the servo activates at exactly (k+1) T, and
// it takes over from the control in force there: its node 0 is the previous plan at (k+1) T.
TEST(PkcPlanner, PlanOfFrameKIsActiveExactlyFromFrameKPlusOneAndContinuesTheAppliedControl)
{
  auto rig = std::make_unique<PkcRig<>>();
  ASSERT_TRUE(rig->started);
  std::uint32_t seen = 0;
  panda::PkcPlan previous{};
  int checked = 0;
  for (int f = 0; f < 3'000; ++f) {
    const std::int64_t t = rig->executive.now_ns();
    rig->executive.run_frames(1);
    if (t % kPeriod == 0 && t > 0) {
      EXPECT_EQ(rig->servo.active_sequence(), static_cast<std::uint32_t>(t / kPeriod)) << "at " << t;
      EXPECT_EQ(rig->servo.active_start_ns(), t);
      EXPECT_EQ(rig->servo.mode(), ServoMode::plan);
    }
    if (rig->mpc.plans_published() != seen) {
      seen = rig->mpc.plans_published();
      const panda::PkcPlan& plan = rig->mpc.last_published();
      EXPECT_EQ(plan.start_ns, (t / kPeriod + 1) * kPeriod);  // published in frame t / T
      EXPECT_EQ(plan.node_count, panda::kPkcNodes);
      EXPECT_EQ(plan.node_spacing_ns, kPeriod);
      if (previous.node_count > 0) {
        EXPECT_EQ(plan.u[0], interpolate(previous, plan.start_ns)) << "plan " << plan.sequence;  // bit-exact
      }
      previous = plan;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 30);
}

// The servo and the MPC task stepped by hand at 1 ms, as the deterministic executive orders them
// (tick, then release at a boundary, then MPC work), except at the 200 ms hand-over, which runs in
// the order `order` gives: how a late servo thread meets the MPC on the Linux backend.
enum class HandOverOrder {
  publish_after_boundary_tick,  // the job of frame 100 ms publishes just after the tick at 200 ms
  release_before_boundary_tick, // the release at 200 ms takes the snapshot of the tick at 199 ms
  next_plan_before_late_tick,   // ... and its job publishes the 300 ms plan before that tick runs
};

struct HandOver {
  double state_error = 0.0;        // |predicted state for 300 ms - the servo's|, q and qd
  double control_error = 0.0;      // |predicted control at 300 ms - the plan's in force there|
  std::uint32_t active_at_200 = 0;  // the servo's plan after the tick at 200 ms
  std::int64_t active_start_at_200 = -1;
};

HandOver hand_over(HandOverOrder order)
{
  auto rig = std::make_unique<PkcRig<>>();
  EXPECT_TRUE(rig->started);
  auto& servo = rig->servo;
  auto& mpc = rig->mpc;
  HandOver result;
  std::vector<panda::PkcPlan> published;
  for (std::int64_t t = 0; t < 300 * kMs; t += kMs) {
    if (t == 200 * kMs) {
      if (order == HandOverOrder::publish_after_boundary_tick) {
        servo.tick(t);
        while (mpc.busy()) {
          mpc.step(1000, t);  // done at its deadline: on time
        }
        mpc.release(t);
      } else {
        while (mpc.busy()) {
          mpc.step(1000, t);
        }
        mpc.release(t);
        if (order == HandOverOrder::next_plan_before_late_tick) {
          while (mpc.busy()) {
            mpc.step(1000, t + 2 * kMs);
          }
        }
        servo.tick(t);
      }
      result.active_at_200 = servo.active_sequence();
      result.active_start_at_200 = servo.active_start_ns();
    } else {
      servo.tick(t);
      if (t % kPeriod == 0) {
        mpc.release(t);
      }
    }
    const bool hold_back = order == HandOverOrder::publish_after_boundary_tick && t >= 100 * kMs && t < 200 * kMs;
    if (!hold_back && mpc.busy()) {
      mpc.step(4, t + kMs);
    }
    if (published.empty() || published.back().sequence != mpc.last_published().sequence) {
      published.push_back(mpc.last_published());
    }
  }
  // The tick at 299 ms commanded the state for 300 ms, which the job released at 200 ms predicted.
  const MpcSnapshot<7>& p = mpc.last_prediction();
  EXPECT_EQ(p.t_ns, 300 * kMs);
  result.state_error = std::max((p.state.q - servo.command().q).cwiseAbs().maxCoeff(),
                                (p.state.qd - servo.command().qd).cwiseAbs().maxCoeff());
  const auto in_force = std::find_if(published.begin(), published.end(),
                                     [](const panda::PkcPlan& plan) { return plan.start_ns == 200 * kMs; });
  EXPECT_NE(in_force, published.end());
  if (in_force != published.end()) {
    result.control_error = (p.u_applied - interpolate(*in_force, 300 * kMs)).cwiseAbs().maxCoeff();
  }
  return result;
}

// A plan published one tick after its start is followed from the tick after (the servo takes every
// plan at its first tick at or after start_ns), and the MPC predicts exactly that: the next
// horizon starts from the servo's state and continues its control, bit for bit.
TEST(PkcPlanner, APlanPublishedJustAfterTheBoundaryTickIsPredictedAsTheServoFollowsIt)
{
  const HandOver h = hand_over(HandOverOrder::publish_after_boundary_tick);
  EXPECT_EQ(h.state_error, 0.0);
  EXPECT_EQ(h.control_error, 0.0);
}

// Released on the snapshot of the tick before a late boundary tick (the state commanded for the
// boundary), the prediction is the same as from the boundary tick's own.
TEST(PkcPlanner, AReleaseOnTheSnapshotBeforeALateBoundaryTickPredictsExactly)
{
  const HandOver h = hand_over(HandOverOrder::release_before_boundary_tick);
  EXPECT_EQ(h.state_error, 0.0);
  EXPECT_EQ(h.control_error, 0.0);
  EXPECT_EQ(h.active_start_at_200, 200 * kMs);
}

// A boundary tick so late that the next plan is already published activates the plan due now
// before it takes the next one: the 200 ms plan is not overwritten and skipped.
TEST(PkcPlanner, ALateBoundaryTickThatFindsTheNextPlanStillActivatesThePlanDueNow)
{
  const HandOver h = hand_over(HandOverOrder::next_plan_before_late_tick);
  EXPECT_EQ(h.active_start_at_200, 200 * kMs);
  EXPECT_EQ(h.active_at_200, 2U);
  EXPECT_EQ(h.state_error, 0.0);
}

// The controller plans in trajectory time; with an executive that starts (and a trajectory that
// begins) at 37 ms, as in the demo after the drives came up, every plan still starts on a release.
TEST(PkcPlanner, PlansAreStampedOnTheExecutiveClockWhenTheTrajectoryStartsLater)
{
  PkcRigOptions late;
  late.t0_ns = 37 * kMs;
  auto rig = std::make_unique<PkcRig<>>(late);
  ASSERT_TRUE(rig->started);
  rig->executive.run_frames(1'000);
  EXPECT_EQ(rig->mpc.plans_published(), 10U);
  EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_invalid_plan), 0U);
  EXPECT_EQ(rig->mpc.last_published().start_ns, late.t0_ns + 10 * kPeriod);
  EXPECT_EQ(rig->servo.active_start_ns(), late.t0_ns + 9 * kPeriod);
}

TEST(PkcPlanner, TwoRunsGiveBitIdenticalTargetsAndPlans)
{
  const PkcRun a = run(PkcRigOptions{}, 6'000);
  const PkcRun b = run(PkcRigOptions{}, 6'000);
  ASSERT_EQ(a.targets.size(), 6'000U * 14U);
  ASSERT_EQ(a.plans.size(), 60U);
  EXPECT_TRUE(test::runs_bit_identical(a, b));
}

TEST(PkcPlanner, SingleSliceAndMultiSliceBudgetsPublishTheSamePlans)
{
  PkcRigOptions single;
  single.mpc_units_per_frame = 1'000;  // prediction and the whole SQP in the release frame's slack
  PkcRigOptions multi;
  multi.mpc_units_per_frame = 1;       // one unit per minor frame: 10 prediction units, then one SQP iteration each
  PkcRigOptions uneven;
  uneven.mpc_units_per_frame = 3;
  const PkcRun a = run(single, 3'000);
  const PkcRun b = run(multi, 3'000);
  const PkcRun c = run(uneven, 3'000);
  ASSERT_EQ(a.plans.size(), 30U);
  EXPECT_TRUE(test::runs_bit_identical(a, b));
  EXPECT_TRUE(test::runs_bit_identical(a, c));
}

TEST(PkcPlanner, WholeRunAllocatesNothingAfterInit)
{
  auto rig = std::make_unique<PkcRig<>>();
  ASSERT_TRUE(rig->started);
  const test::NoHeapScope scope;
  rig->executive.run_frames(6'000);
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_EQ(rig->mpc.plans_published(), 60U);
}

// The PKC in nullspace coordinates (one variable per node) as the firmware's planner: the same
// executed motion as in joint space (B3: 55.9 % of m0), every plan on time, bit-identical
// reruns and no heap after init.
TEST(PkcPlanner, InNullspaceCoordinatesRunsTheSameMotionOnTheDeterministicExecutive)
{
  using NullspaceRig = PkcRig<panda::PkcNullspacePlanner, panda::PkcNullspaceMpc>;
  auto rig = std::make_unique<NullspaceRig>();
  ASSERT_TRUE(rig->started);
  double m0 = 0.0;
  double m_min = 1e9;
  {
    const test::NoHeapScope scope;
    for (int f = 0; f < 6'000; ++f) {
      rig->executive.run_frames(1);
      m0 = f == 0 ? rig->servo.manipulability() : m0;
      m_min = std::min(m_min, rig->servo.manipulability());
    }
    EXPECT_EQ(scope.allocations(), 0U);
  }
  EXPECT_NEAR(m_min / m0, 0.559, 0.005);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::none);
  EXPECT_EQ(rig->mpc.plans_published(), 60U);
  EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_failed), 0U);
  EXPECT_EQ(rig->mpc.deadline_misses(), 0U);
  EXPECT_EQ(rig->mpc.previous_plan_fallbacks(), 0U);
  EXPECT_EQ(rig->servo.asc_fallbacks(), 0U);
  const PkcRun a = run<NullspaceRig>({}, 1'500);
  const PkcRun b = run<NullspaceRig>({}, 1'500);
  EXPECT_TRUE(test::runs_bit_identical(a, b));
}

}  // namespace
}  // namespace pkc::firmware
