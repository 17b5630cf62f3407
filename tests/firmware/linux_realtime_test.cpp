// The Linux real-time backend with the real tasks: it runs every servo tick and releases the
// MPC each major frame, whether or not the process may use SCHED_FIFO (it then reports
// degraded instead of failing), and nothing when a task is configured for another period than
// the schedule's or an MPC slice of no work. Counts only: timing is never a pass/fail criterion here.

#include "firmware/runtime/linux_realtime_executive.hpp"
#include "tests/firmware/panda_rig.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

namespace pkc::firmware {
namespace {

TEST(LinuxRealtimeExecutive, RunsEveryServoTickAndEveryMpcReleaseEvenWhenDegraded)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  linux_rt::RealtimeSettings settings;
  linux_rt::LinuxRealtimeExecutive<panda::Servo, test::PandaRig<>::Mpc> exec(default_schedule(), rig->servo, &rig->mpc,
                                                                            settings, 0);
  const linux_rt::RealtimeRunReport report = exec.run_frames(300);
  if (report.degraded()) {
    std::printf("degraded: %s | %s | %s\n", report.servo_thread.warning, report.mpc_thread.warning,
                report.memory.warning);
  }
  ASSERT_NE(report.servo_thread.status, linux_rt::ThreadStart::failed);
  ASSERT_NE(report.mpc_thread.status, linux_rt::ThreadStart::failed);
  EXPECT_EQ(report.stats.minor_frames, 300U);
  EXPECT_EQ(rig->servo.ticks(), 300U);
  EXPECT_EQ(rig->arm.writes(), 300U);
  EXPECT_EQ(rig->mpc.cycles(), 3U);
  for (const hal::JointTarget& t : rig->arm.last_targets()) {
    EXPECT_TRUE(std::isfinite(t.position) && std::isfinite(t.velocity));
  }
}

// An MPC task whose every job takes kUnitsPerJob work units, whatever the slices: it counts the
// units it ran, so the report can be checked against it exactly, independent of timing.
class FixedWorkMpc {
public:
  static constexpr int kUnitsPerJob = 26;

  MpcRelease release(std::int64_t)
  {
    const bool aborted = left_ > 0;
    left_ = kUnitsPerJob;
    return aborted ? MpcRelease::aborted_and_started : MpcRelease::started;
  }

  template <typename Clock>
  int step(int units, Clock)
  {
    const int used = units < left_ ? units : left_;
    left_ -= used;
    ran_ += static_cast<std::uint64_t>(used);
    return used;
  }

  [[nodiscard]] bool snapshot_ready(std::int64_t) const { return true; }
  [[nodiscard]] bool busy() const { return left_ > 0; }
  [[nodiscard]] std::int64_t period_ns() const { return 100'000'000; }
  [[nodiscard]] std::int64_t servo_period_ns() const { return 1'000'000; }
  [[nodiscard]] std::uint64_t units_ran() const { return ran_; }

private:
  int left_ = 0;
  std::uint64_t ran_ = 0;
};

// The report's MPC work units are the units the slices used, not the units they were offered: with
// 3 per slice the last slice of each 26-unit job uses 2.
TEST(LinuxRealtimeExecutive, CountsTheMpcWorkUnitsTheSlicesUsed)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  FixedWorkMpc mpc;
  linux_rt::RealtimeSettings settings;
  settings.mpc_units_per_slice = 3;
  linux_rt::LinuxRealtimeExecutive<panda::Servo, FixedWorkMpc> exec(default_schedule(), rig->servo, &mpc, settings, 0);
  const linux_rt::RealtimeRunReport report = exec.run_frames(300);
  ASSERT_NE(report.mpc_thread.status, linux_rt::ThreadStart::failed);
  EXPECT_EQ(report.stats.mpc_work_units, mpc.units_ran());
}

// With the real tasks, each completed ASC-planner job ran one unit per node (16) and at least one
// prediction unit (10 Euler steps each). How many prediction units depends on the snapshot's age,
// and so on the CPU time the threads got: the MPC may wake late to a newer snapshot. On a loaded
// machine without SCHED_FIFO the servo wakes up to 20 ms late, which would stop the arm
// (StopReason::overrun, tested apart) before any job; here it may not. A run in which still no
// job completed has nothing to count and is skipped.
TEST(LinuxRealtimeExecutive, CountsAtLeastTheUnitsOfTheJobsThatPublishedAPlan)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  linux_rt::RealtimeSettings settings;
  settings.servo_max_lateness_ns = 10'000'000'000;
  linux_rt::LinuxRealtimeExecutive<panda::Servo, test::PandaRig<>::Mpc> exec(default_schedule(), rig->servo, &rig->mpc,
                                                                            settings, 0);
  const linux_rt::RealtimeRunReport report = exec.run_frames(300);
  ASSERT_NE(report.mpc_thread.status, linux_rt::ThreadStart::failed);
  if (rig->mpc.plans_published() == 0) {
    GTEST_SKIP() << "no MPC job completed in the run";
  }
  constexpr std::uint64_t kMinUnitsPerJob = 1 + 16;
  EXPECT_GE(report.stats.mpc_work_units, kMinUnitsPerJob * rig->mpc.plans_published());
}

TEST(LinuxRealtimeExecutive, RunsNothingWhenTheMpcTaskIsConfiguredForAnotherPeriod)
{
  test::RigOptions options;
  options.mpc_period_ns = 50'000'000;  // the task's deadlines 50 ms apart
  auto rig = std::make_unique<test::PandaRig<>>(options);
  ASSERT_TRUE(rig->started);
  linux_rt::LinuxRealtimeExecutive<panda::Servo, test::PandaRig<>::Mpc> exec(default_schedule(), rig->servo, &rig->mpc,
                                                                            linux_rt::RealtimeSettings{}, 0);
  const linux_rt::RealtimeRunReport report = exec.run_frames(300);
  EXPECT_EQ(report.schedule, ScheduleStatus::mpc_period_mismatch);
  EXPECT_EQ(report.stats.minor_frames, 0U);
  EXPECT_EQ(rig->servo.ticks(), 0U);
}

// A slice of zero work units would leave every MPC job without progress until its deadline.
TEST(LinuxRealtimeExecutive, RunsNothingWhenAnMpcSliceHasNoWorkUnits)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  linux_rt::RealtimeSettings settings;
  settings.mpc_units_per_slice = 0;
  linux_rt::LinuxRealtimeExecutive<panda::Servo, test::PandaRig<>::Mpc> exec(default_schedule(), rig->servo, &rig->mpc,
                                                                            settings, 0);
  const linux_rt::RealtimeRunReport report = exec.run_frames(300);
  EXPECT_EQ(report.schedule, ScheduleStatus::mpc_without_work_budget);
  EXPECT_EQ(report.stats.minor_frames, 0U);
  EXPECT_EQ(rig->servo.ticks(), 0U);
  EXPECT_EQ(rig->mpc.cycles(), 0U);
}

// Without a servo thread the MPC thread is never started, and the report says so.
TEST(LinuxRealtimeExecutive, ReportsTheMpcThreadNotStartedWhenTheServoThreadFailed)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  linux_rt::RealtimeSettings settings;
  settings.servo.priority = 0;  // outside SCHED_FIFO's 1..99: the servo thread does not start
  linux_rt::LinuxRealtimeExecutive<panda::Servo, test::PandaRig<>::Mpc> exec(default_schedule(), rig->servo, &rig->mpc,
                                                                            settings, 0);
  const linux_rt::RealtimeRunReport report = exec.run_frames(10);
  EXPECT_EQ(report.servo_thread.status, linux_rt::ThreadStart::failed);
  EXPECT_EQ(report.mpc_thread.status, linux_rt::ThreadStart::failed);
  EXPECT_TRUE(report.degraded());
  EXPECT_EQ(rig->servo.ticks(), 0U);
  EXPECT_EQ(rig->mpc.cycles(), 0U);
}

TEST(RealtimeRunReport, IsDegradedWhenTheMpcThreadFailedToStart)
{
  linux_rt::RealtimeRunReport report;
  report.servo_thread.status = linux_rt::ThreadStart::realtime;
  report.mpc_thread.status = linux_rt::ThreadStart::realtime;
  report.memory.status = linux_rt::MemoryLock::locked;
  EXPECT_FALSE(report.degraded());
  report.mpc_thread.status = linux_rt::ThreadStart::failed;
  EXPECT_TRUE(report.degraded());
}

// The servo behind a tick that takes longer than its period: each tick starts later than the
// last (however fast the machine, a 1.5 ms tick cannot keep a 1 ms schedule), and once one
// starts more than servo_max_lateness_ns late the executive stops the arm.
struct SlowServo {
  panda::Servo* servo;
  void tick(std::int64_t t_ns)
  {
    servo->tick(t_ns);
    std::this_thread::sleep_for(std::chrono::microseconds(1500));
  }
  void request_stop(StopReason reason) { servo->request_stop(reason); }
  [[nodiscard]] std::int64_t period_ns() const { return servo->period_ns(); }
  [[nodiscard]] std::int64_t plan_wait_limit_ns() const { return servo->plan_wait_limit_ns(); }
};

TEST(LinuxRealtimeExecutive, StopsTheArmWhenTheServoFallsBehindItsSchedule)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  SlowServo slow{&rig->servo};
  linux_rt::LinuxRealtimeExecutive<SlowServo, test::PandaRig<>::Mpc> exec(default_schedule(), slow, nullptr,
                                                                         linux_rt::RealtimeSettings{}, 0);
  const linux_rt::RealtimeRunReport report = exec.run_frames(100);
  ASSERT_NE(report.servo_thread.status, linux_rt::ThreadStart::failed);
  EXPECT_EQ(rig->servo.ticks(), 100U);
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::overrun);
  EXPECT_NE(rig->servo.mode(), ServoMode::asc);
}

TEST(RealtimeThread, RunsUnderTheDefaultPolicyWhenRealTimeIsNotRequested)
{
  std::atomic<bool> ran{false};
  linux_rt::RealtimeThreadConfig config;
  config.realtime = false;
  linux_rt::RealtimeThread thread;
  const linux_rt::ThreadStartResult result =
      thread.start(config, [](void* flag) { static_cast<std::atomic<bool>*>(flag)->store(true); }, &ran);
  thread.join();
  EXPECT_EQ(result.status, linux_rt::ThreadStart::degraded);
  EXPECT_FALSE(result.fifo);
  EXPECT_EQ(result.error, 0);
  EXPECT_TRUE(ran.load());
}

// A priority outside SCHED_FIFO's 1..99 is a configuration error, not a lack of permission.
TEST(RealtimeThread, RefusesAnInvalidFifoPriority)
{
  linux_rt::RealtimeThreadConfig config;
  config.priority = 0;
  linux_rt::RealtimeThread thread;
  const linux_rt::ThreadStartResult result = thread.start(config, [](void*) {}, nullptr);
  thread.join();
  EXPECT_EQ(result.status, linux_rt::ThreadStart::failed);
  EXPECT_EQ(result.error, EINVAL);
}

}  // namespace
}  // namespace pkc::firmware
