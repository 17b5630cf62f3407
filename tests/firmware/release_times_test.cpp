// Release times on the virtual clock: exact counts and spacings, and when a plan becomes active;
// and what the executive measures with a scripted stopwatch: execution times and servo overruns.

#include "firmware/executive/deterministic_executive.hpp"
#include "tests/firmware/panda_rig.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

namespace pkc::firmware {
namespace {

struct RecordingServo {
  std::vector<std::int64_t> ticks;
  std::int64_t period = 1'000'000;
  std::int64_t plan_wait = 500'000'000;
  void tick(std::int64_t t) { ticks.push_back(t); }
  [[nodiscard]] std::int64_t period_ns() const { return period; }
  [[nodiscard]] std::int64_t plan_wait_limit_ns() const { return plan_wait; }
};

struct RecordingMpc {
  std::vector<std::int64_t> releases;
  int left = 0;
  MpcRelease release(std::int64_t t)
  {
    releases.push_back(t);
    left = 3;
    return MpcRelease::started;
  }
  int step(int units, std::int64_t)
  {
    const int used = units < left ? units : left;
    left -= used;
    return used;
  }
  [[nodiscard]] bool busy() const { return left > 0; }
  std::int64_t period = 100'000'000;
  std::int64_t servo_period = 1'000'000;
  [[nodiscard]] std::int64_t period_ns() const { return period; }
  [[nodiscard]] std::int64_t servo_period_ns() const { return servo_period; }
};

TEST(DeterministicExecutive, RunsTheServoTenThousandTimesAndTheMpcOneHundredTimesInTenSeconds)
{
  RecordingServo servo;
  RecordingMpc mpc;
  servo.ticks.reserve(10'000);
  const NullStopwatch watch;
  DeterministicExecutive<RecordingServo, RecordingMpc, NullStopwatch> exec(default_schedule(), servo, &mpc, watch, 0);
  ASSERT_EQ(exec.validate(), ScheduleStatus::ok);
  exec.run_frames(10'000);
  ASSERT_EQ(servo.ticks.size(), 10'000U);
  for (std::size_t k = 0; k < servo.ticks.size(); ++k) {
    ASSERT_EQ(servo.ticks[k], static_cast<std::int64_t>(k) * 1'000'000) << "tick " << k;
  }
  ASSERT_EQ(mpc.releases.size(), 100U);
  for (std::size_t k = 0; k < mpc.releases.size(); ++k) {
    ASSERT_EQ(mpc.releases[k], static_cast<std::int64_t>(k) * 100'000'000) << "release " << k;
  }
  EXPECT_EQ(exec.stats().mpc_cycle.count(), 100U);
  EXPECT_EQ(exec.stats().mpc_work_units, 300U);
}

// A stopwatch the tasks below advance by the execution time the test scripts for them.
struct ScriptedStopwatch {
  std::int64_t* clock_ns;
  [[nodiscard]] std::int64_t now_ns() const { return *clock_ns; }
};

struct TimedServo : RecordingServo {
  std::int64_t* clock_ns = nullptr;
  std::vector<std::int64_t> tick_ns;  // execution time of tick k
  void tick(std::int64_t t)
  {
    *clock_ns += tick_ns[ticks.size()];
    RecordingServo::tick(t);
  }
};

struct TimedMpc : RecordingMpc {
  std::int64_t* clock_ns = nullptr;
  static constexpr std::int64_t kUnitNs = 10'000;
  int step(int units, std::int64_t slice_end_ns)
  {
    const int used = RecordingMpc::step(units, slice_end_ns);
    *clock_ns += used * kUnitNs;
    return used;
  }
};

// The servo's budget is 500 us: a tick of 650 us overruns by 150 us, one of 501 us by 1 us, one of
// exactly 500 us not at all; the servo is never delayed for it, and the MPC's slices are timed apart.
TEST(DeterministicExecutive, RecordsEachServoTickAboveItsBudgetWithItsFrameAndExcess)
{
  std::int64_t clock_ns = 0;
  TimedServo servo;
  servo.clock_ns = &clock_ns;
  servo.tick_ns.assign(10, 300'000);
  servo.tick_ns[3] = 650'000;
  servo.tick_ns[7] = 501'000;
  servo.tick_ns[8] = 500'000;
  TimedMpc mpc;
  mpc.clock_ns = &clock_ns;
  const ScriptedStopwatch watch{&clock_ns};
  DeterministicExecutive<TimedServo, TimedMpc, ScriptedStopwatch> exec(default_schedule(), servo, &mpc, watch, 0);
  ASSERT_EQ(exec.run_frames(10), ScheduleStatus::ok);

  const ExecutiveStats& stats = exec.stats();
  ASSERT_EQ(stats.servo_overruns.total(), 2U);
  EXPECT_EQ(stats.servo_overruns[0].task, TaskId::servo);
  EXPECT_EQ(stats.servo_overruns[0].frame, 3);
  EXPECT_EQ(stats.servo_overruns[0].by_ns, 150'000);
  EXPECT_FALSE(stats.servo_overruns[0].aborted);
  EXPECT_EQ(stats.servo_overruns[1].frame, 7);
  EXPECT_EQ(stats.servo_overruns[1].by_ns, 1'000);
  for (std::size_t k = 0; k < servo.ticks.size(); ++k) {
    EXPECT_EQ(servo.ticks[k], static_cast<std::int64_t>(k) * 1'000'000) << "tick " << k;
  }
  EXPECT_EQ(stats.servo.count(), 10U);
  EXPECT_EQ(stats.servo.min_ns(), 300'000);
  EXPECT_EQ(stats.servo.max_ns(), 650'000);
  EXPECT_EQ(stats.mpc_slice.count(), 1U);  // the job of 3 units fits the first frame's budget of 4
  EXPECT_EQ(stats.mpc_slice.max_ns(), 3 * TimedMpc::kUnitNs);
  EXPECT_EQ(stats.mpc_cycle.max_ns(), 3 * TimedMpc::kUnitNs);
}

TEST(DeterministicExecutive, RunsNothingOnAScheduleThatFailsValidation)
{
  RecordingServo servo;
  RecordingMpc mpc;
  Schedule schedule = default_schedule();
  schedule.tasks[1].period_ns = 0;  // would be a modulo by zero in every frame
  const NullStopwatch watch;
  DeterministicExecutive<RecordingServo, RecordingMpc, NullStopwatch> exec(schedule, servo, &mpc, watch, 0);
  EXPECT_EQ(exec.run_frames(10), ScheduleStatus::period_not_on_minor_grid);
  EXPECT_TRUE(servo.ticks.empty());
  EXPECT_EQ(exec.stats().minor_frames, 0U);
}

// A servo that stops for a stale plan after 500 ms cannot wait for a first plan valid from 600 ms.
TEST(DeterministicExecutive, RunsNothingWhenTheServoWouldGiveUpBeforeTheFirstPlan)
{
  const NullStopwatch watch;
  RecordingServo servo;
  RecordingMpc mpc;
  mpc.period = 600'000'000;
  DeterministicExecutive<RecordingServo, RecordingMpc, NullStopwatch> exec(default_schedule(600'000'000), servo, &mpc,
                                                                          watch, 0);
  EXPECT_EQ(exec.run_frames(10), ScheduleStatus::plan_wait_below_first_plan);
  EXPECT_TRUE(servo.ticks.empty());
  servo.plan_wait = 600'000'001;
  DeterministicExecutive<RecordingServo, RecordingMpc, NullStopwatch> patient(default_schedule(600'000'000), servo, &mpc,
                                                                             watch, 0);
  EXPECT_EQ(patient.run_frames(10), ScheduleStatus::ok);
}

TEST(DeterministicExecutive, RunsNothingWhenATaskIsConfiguredForAnotherPeriod)
{
  const NullStopwatch watch;
  {
    RecordingServo servo;
    RecordingMpc mpc;
    mpc.period = 50'000'000;  // deadlines 50 ms apart on a 100 ms schedule
    DeterministicExecutive<RecordingServo, RecordingMpc, NullStopwatch> exec(default_schedule(), servo, &mpc, watch, 0);
    EXPECT_EQ(exec.run_frames(10), ScheduleStatus::mpc_period_mismatch);
    EXPECT_TRUE(servo.ticks.empty());
  }
  {
    RecordingServo servo;
    servo.period = 2'000'000;  // h_RT of 2 ms on a 1 ms minor frame
    DeterministicExecutive<RecordingServo, RecordingMpc, NullStopwatch> exec(default_schedule(), servo, nullptr, watch, 0);
    EXPECT_EQ(exec.run_frames(10), ScheduleStatus::servo_period_mismatch);
    EXPECT_TRUE(servo.ticks.empty());
  }
  {
    RecordingServo servo;
    RecordingMpc mpc;
    mpc.servo_period = 2'000'000;  // the MPC would predict the initial state with 2 ms steps
    DeterministicExecutive<RecordingServo, RecordingMpc, NullStopwatch> exec(default_schedule(), servo, &mpc, watch, 0);
    EXPECT_EQ(exec.run_frames(10), ScheduleStatus::servo_period_mismatch);
    EXPECT_TRUE(mpc.releases.empty());
  }
}

TEST(DeterministicExecutive, HonoursAConfiguredMpcPeriodAndOffset)
{
  RecordingServo servo;
  RecordingMpc mpc;
  mpc.period = 50'000'000;
  Schedule schedule = default_schedule(50'000'000);
  schedule.tasks[1].offset_ns = 3'000'000;
  ASSERT_EQ(schedule.validate(), ScheduleStatus::ok);
  const NullStopwatch watch;
  DeterministicExecutive<RecordingServo, RecordingMpc, NullStopwatch> exec(schedule, servo, &mpc, watch, 0);
  exec.run_frames(1'000);
  ASSERT_EQ(mpc.releases.size(), 20U);
  EXPECT_EQ(mpc.releases.front(), 3'000'000);
  EXPECT_EQ(mpc.releases.back(), 953'000'000);
}

TEST(PandaRuntime, RunsTheServoTenThousandTimesAndPublishesOnePlanPerMpcCycleInTenSeconds)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  rig->executive.run_frames(10'000);
  EXPECT_EQ(rig->servo.ticks(), 10'000U);
  EXPECT_EQ(rig->arm.writes(), 10'000U);
  EXPECT_EQ(rig->mpc.cycles(), 100U);
  EXPECT_EQ(rig->executive.mpc_releases(), 100U);
  EXPECT_EQ(rig->mpc.plans_published(), 100U);
  EXPECT_EQ(rig->mpc.deadline_misses(), 0U);
  EXPECT_EQ(rig->servo.mode(), ServoMode::plan);
}

// The plan published in major frame k (during [k T, (k+1) T)) is activated by the servo's tick at
// exactly (k+1) T, and the servo's tick one millisecond earlier still ran the plan before it.
TEST(PandaRuntime, PlanPublishedInFrameKBecomesActiveExactlyAtTheStartOfFrameKPlusOne)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  constexpr std::int64_t kPeriod = 100'000'000;
  std::vector<std::uint32_t> active_before(100, 0);
  for (int f = 0; f < 10'000; ++f) {
    const std::int64_t t = rig->executive.now_ns();
    rig->executive.run_frames(1);
    if ((t + 1'000'000) % kPeriod == 0) {
      active_before[static_cast<std::size_t>((t + 1'000'000) / kPeriod) % 100] = rig->servo.active_sequence();
    }
  }
  const auto& published = rig->mpc.log();
  const auto& servo_log = rig->servo.log();
  int checked = 0;
  for (std::size_t i = 0; i < published.size(); ++i) {
    if (published[i].kind != EventKind::plan_published) {
      continue;
    }
    const std::uint32_t seq = published[i].detail;
    const std::int64_t frame = published[i].t_ns / kPeriod;
    // Completion is stamped at the end of its slice: a plan finished in the slice ending at
    // (k+1) T belongs to frame k.
    const std::int64_t frame_of_publish = (published[i].t_ns - 1) / kPeriod;
    ASSERT_LE(frame - frame_of_publish, 1);
    bool activated = false;
    for (std::size_t j = 0; j < servo_log.size(); ++j) {
      if (servo_log[j].kind == EventKind::plan_activated && servo_log[j].detail == seq) {
        EXPECT_EQ(servo_log[j].t_ns, (frame_of_publish + 1) * kPeriod) << "plan " << seq;
        activated = true;
      }
    }
    EXPECT_TRUE(activated || frame_of_publish == 99) << "plan " << seq << " never activated";
    if (frame_of_publish + 1 < 100) {
      EXPECT_EQ(active_before[static_cast<std::size_t>(frame_of_publish + 1)], seq - 1) << "plan " << seq;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 100);
}

}  // namespace
}  // namespace pkc::firmware
