#pragma once
// The Linux real-time backend of the cyclic executive, with the deterministic backend's logic:
// the servo in a SCHED_FIFO thread woken every minor frame by clock_nanosleep(CLOCK_MONOTONIC,
// TIMER_ABSTIME) on an absolute grid (no drift), the MPC in a second, lower-priority thread that
// is released at each major-frame boundary (just after the servo's tick there) and runs
// step() slices, checking the clock between slices so a job that runs into the next release is
// handled by MpcTask's overrun policy. Memory is locked and stacks prefaulted; where real-time
// scheduling, pinning or locking is refused the run goes on with a warning.
//
// Tasks see scheduled times (t0 + k * period), never wake-up times, so the servo's arithmetic is
// the deterministic backend's; wake-up lateness goes to the statistics. A servo tick that starts
// late runs immediately (ticks are never skipped) and is recorded as an overrun with its
// lateness when that exceeds the servo's budget; one that starts more than
// servo_max_lateness_ns late stops the arm (StopReason::overrun). The MPC thread asks for
// SCHED_FIFO only if the servo got it: a real-time MPC would otherwise preempt the servo.

#include "firmware/executive/executive_stats.hpp"
#include "firmware/executive/schedule.hpp"
#include "firmware/runtime/memory_lock.hpp"
#include "firmware/runtime/realtime_thread.hpp"
#include "firmware/tasks/mpc_release.hpp"
#include "firmware/tasks/state_snapshot.hpp"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <ctime>

namespace pkc::firmware::linux_rt {

struct RealtimeSettings {
  RealtimeThreadConfig servo{"pkc-servo", 80, -1, 256 * 1024, 64 * 1024};
  RealtimeThreadConfig mpc{"pkc-mpc", 60, -1, 1024 * 1024, 128 * 1024};
  bool lock_memory = true;
  std::int64_t mpc_release_delay_ns = 200'000;  // after the boundary, so the servo's tick there came first
  // How long the release waits, polling, for the servo's snapshot of the boundary tick when that
  // tick runs late; after it the job predicts from the older snapshot.
  std::int64_t mpc_snapshot_wait_ns = 2'000'000;
  int mpc_units_per_slice = 1;  // clock checked between slices; <= 0 is refused (the job could never progress)
  // A servo tick that starts later than this after its scheduled time stops the arm
  // (StopReason::overrun): behind by more, the drives get stale, bunched set-points.
  std::int64_t servo_max_lateness_ns = 5'000'000;
  std::int64_t start_delay_ns = 5'000'000;      // time for both threads to be up before tick 0
};

struct RealtimeRunReport {
  ScheduleStatus schedule = ScheduleStatus::ok;  // not ok: nothing ran
  ThreadStartResult servo_thread;
  ThreadStartResult mpc_thread;
  MemoryLockResult memory;
  ExecutiveStats stats;
  ExecutionStats servo_wakeup_latency;  // actual minus scheduled wake-up
  std::int64_t t0_ns = 0;               // CLOCK_MONOTONIC time of tick 0
  [[nodiscard]] bool degraded() const
  {
    return servo_thread.status != ThreadStart::realtime || mpc_thread.status != ThreadStart::realtime ||
           memory.status != MemoryLock::locked;
  }
};

inline std::int64_t monotonic_ns()
{
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline void sleep_until(std::int64_t t_ns)
{
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// Tasks get times relative to the run's start on the monotonic clock: `time_base_ns` is added to
// each (0 makes the first tick t = 0, like a deterministic run from 0).
template <typename Servo, typename Mpc>
class LinuxRealtimeExecutive {
public:
  LinuxRealtimeExecutive(const Schedule& schedule, Servo& servo, Mpc* mpc, const RealtimeSettings& settings,
                         std::int64_t time_base_ns)
      : schedule_(schedule), servo_(&servo), mpc_(mpc), settings_(settings), time_base_ns_(time_base_ns)
  {
  }

  // Runs `frames` minor frames, then stops both threads. Blocks. On a schedule that fails
  // validate_tasks() (the table and the tasks' periods), or an MPC slice of no work units, nothing
  // runs and the report says why.
  RealtimeRunReport run_frames(std::int64_t frames)
  {
    report_ = RealtimeRunReport{};
    report_.schedule = validate_tasks(schedule_, *servo_, mpc_);
    if (report_.schedule == ScheduleStatus::ok && mpc_ != nullptr && settings_.mpc_units_per_slice <= 0) {
      report_.schedule = ScheduleStatus::mpc_without_work_budget;
    }
    if (report_.schedule != ScheduleStatus::ok) {
      return report_;
    }
    frames_ = frames;
    servo_done_.store(false, std::memory_order_relaxed);
    if (settings_.lock_memory) {
      report_.memory = lock_memory();
    } else {
      report_.memory = MemoryLockResult{MemoryLock::not_permitted, 0, "memory locking not requested"};
    }
    report_.t0_ns = monotonic_ns() + settings_.start_delay_ns;
    RealtimeThread servo_thread;
    RealtimeThread mpc_thread;
    report_.servo_thread = servo_thread.start(settings_.servo, &LinuxRealtimeExecutive::servo_body, this);
    if (report_.servo_thread.status != ThreadStart::failed && mpc_ != nullptr) {
      // A real-time MPC beside a servo under SCHED_OTHER would preempt it whenever they share a CPU.
      RealtimeThreadConfig mpc_config = settings_.mpc;
      mpc_config.realtime = report_.servo_thread.fifo;
      report_.mpc_thread = mpc_thread.start(mpc_config, &LinuxRealtimeExecutive::mpc_body, this);
    } else if (mpc_ != nullptr) {
      report_.mpc_thread = ThreadStartResult{ThreadStart::failed, 0, "not started: the servo thread failed to start"};
    } else {
      report_.mpc_thread = ThreadStartResult{ThreadStart::realtime, 0, ""};  // no MPC task: nothing degraded
    }
    servo_thread.join();
    servo_done_.store(true, std::memory_order_release);
    mpc_thread.join();
    if (report_.memory.status == MemoryLock::locked) {
      unlock_memory();
    }
    report_.stats = stats_;
    report_.stats.mpc_slice = mpc_slice_;
    report_.stats.mpc_cycle = mpc_cycle_;
    report_.stats.mpc_work_units = mpc_work_units_;
    report_.servo_wakeup_latency = wakeup_;
    return report_;
  }

private:
  static constexpr std::int64_t kSnapshotPollNs = 50'000;

  static void servo_body(void* self) { static_cast<LinuxRealtimeExecutive*>(self)->servo_loop(); }
  static void mpc_body(void* self) { static_cast<LinuxRealtimeExecutive*>(self)->mpc_loop(); }

  void servo_loop()
  {
    const std::int64_t period = schedule_.minor_frame_ns;
    const std::int64_t budget = schedule_.task(TaskId::servo).budget_ns;
    for (std::int64_t k = 0; k < frames_; ++k) {
      const std::int64_t wake = report_.t0_ns + k * period;
      sleep_until(wake);
      const std::int64_t start = monotonic_ns();
      if (start - wake > settings_.servo_max_lateness_ns) {
        servo_->request_stop(StopReason::overrun);
      }
      servo_->tick(time_base_ns_ + k * period);
      const std::int64_t end = monotonic_ns();
      wakeup_.record(start - wake);
      stats_.servo.record(end - start);
      ++stats_.minor_frames;
      if (budget > 0 && end - wake > budget) {
        stats_.servo_overruns.record(Overrun{TaskId::servo, k, end - wake - budget, false});
      }
    }
  }

  void mpc_loop()
  {
    const TaskSpec& spec = schedule_.task(TaskId::mpc);
    const std::int64_t minor = schedule_.minor_frame_ns;
    std::int64_t job_time = 0;
    for (std::int64_t release = spec.offset_ns; release < frames_ * minor; release += spec.period_ns) {
      sleep_until(report_.t0_ns + release + settings_.mpc_release_delay_ns);
      if (servo_done_.load(std::memory_order_acquire)) {
        return;
      }
      // Released on the boundary tick's snapshot if it comes within the wait. An older one predicts
      // the same state (the prediction follows the servo's own rule for taking plans), only over a
      // longer stretch.
      const std::int64_t wait_until = report_.t0_ns + release + settings_.mpc_snapshot_wait_ns;
      while (!mpc_->snapshot_ready(time_base_ns_ + release) && monotonic_ns() < wait_until) {
        sleep_until(monotonic_ns() + kSnapshotPollNs);
      }
      const MpcRelease outcome = mpc_->release(time_base_ns_ + release);
      if (aborted_a_job(outcome)) {
        mpc_cycle_.record(job_time);  // the aborted job, release to abort
      }
      if (outcome != MpcRelease::skipped_busy) {
        job_time = 0;
      }
      const std::int64_t next_release = report_.t0_ns + release + spec.period_ns;
      const auto task_now = [this] { return time_base_ns_ + (monotonic_ns() - report_.t0_ns); };
      while (mpc_->busy() && monotonic_ns() < next_release) {
        const std::int64_t start = monotonic_ns();
        // A job done past its deadline is late; its units count as the deterministic backend counts them.
        mpc_work_units_ += static_cast<std::uint64_t>(mpc_->step(settings_.mpc_units_per_slice, task_now));
        const std::int64_t slice = monotonic_ns() - start;
        mpc_slice_.record(slice);
        job_time += slice;
        if (!mpc_->busy()) {
          mpc_cycle_.record(job_time);
        }
      }
    }
  }

  Schedule schedule_;
  Servo* servo_;
  Mpc* mpc_;
  RealtimeSettings settings_;
  std::int64_t time_base_ns_;
  std::int64_t frames_ = 0;
  std::atomic<bool> servo_done_{false};
  RealtimeRunReport report_;
  ExecutiveStats stats_;         // servo thread
  ExecutionStats wakeup_;        // servo thread
  ExecutionStats mpc_slice_;     // MPC thread
  ExecutionStats mpc_cycle_;     // MPC thread
  std::uint64_t mpc_work_units_ = 0;  // MPC thread
};

}  // namespace pkc::firmware::linux_rt
