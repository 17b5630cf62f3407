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
  EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_non_finite), 0U);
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
  EXPECT_EQ(rig->mpc.log().total(EventKind::mpc_non_finite), 0U);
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
