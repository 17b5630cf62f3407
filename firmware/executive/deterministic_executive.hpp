#pragma once
// The deterministic backend of the cyclic executive: a virtual clock advanced one minor frame at
// a time. In each minor frame the servo runs first, at the frame's start; then, on a major-frame
// boundary (plus the MPC's offset), the MPC is released; then the MPC gets the frame's slack as a
// budget of work units. Nothing depends on wall time, so a run is bit-for-bit reproducible, and
// as long as every MPC job completes before its deadline, the slice size does not change a plan.
//
// Overruns: the servo's execution time is measured (statistics only) and a tick above its budget
// is recorded with its frame and excess; the servo is never delayed or skipped. MPC overruns
// follow MpcTask's policy (deadline miss, skipped release, late plan discarded, abort).

#include "firmware/executive/executive_stats.hpp"
#include "firmware/executive/schedule.hpp"
#include "firmware/executive/stopwatch.hpp"
#include "firmware/tasks/mpc_release.hpp"

#include <cstdint>

namespace pkc::firmware {

// Servo: tick(t_ns), period_ns(). Mpc: release(t_ns) -> MpcRelease, step(units, slice_end_ns) ->
// units, busy(), period_ns(), servo_period_ns().
template <typename Servo, typename Mpc, Stopwatch Watch>
class DeterministicExecutive {
public:
  // `mpc` may be null: a servo-only run (RMRC or ASC).
  DeterministicExecutive(const Schedule& schedule, Servo& servo, Mpc* mpc, const Watch& watch, std::int64_t t0_ns)
      : schedule_(schedule), servo_(&servo), mpc_(mpc), watch_(&watch), t0_ns_(t0_ns),
        status_(validate_tasks(schedule_, *servo_, mpc_))
  {
  }

  // The table and the tasks' periods, checked once: neither changes after construction.
  [[nodiscard]] ScheduleStatus validate() const { return status_; }

  // Virtual time of the next minor frame's start.
  [[nodiscard]] std::int64_t now_ns() const
  {
    return t0_ns_ + static_cast<std::int64_t>(stats_.minor_frames) * schedule_.minor_frame_ns;
  }

  // Runs nothing on a schedule that fails validate() (a zero period would divide by zero, a task
  // configured for another period would integrate or set deadlines off the clock).
  ScheduleStatus run_frames(std::int64_t frames)
  {
    if (status_ != ScheduleStatus::ok) {
      return status_;
    }
    for (std::int64_t f = 0; f < frames; ++f) {
      run_minor_frame();
    }
    return status_;
  }

  [[nodiscard]] const ExecutiveStats& stats() const { return stats_; }
  [[nodiscard]] std::uint64_t mpc_releases() const { return releases_; }

private:
  void run_minor_frame()
  {
    const std::int64_t t = now_ns();
    const std::int64_t frame = static_cast<std::int64_t>(stats_.minor_frames);
    const TaskSpec& servo_spec = schedule_.task(TaskId::servo);
    const std::int64_t servo_start = watch_->now_ns();
    servo_->tick(t);
    const std::int64_t servo_time = watch_->now_ns() - servo_start;
    stats_.servo.record(servo_time);
    if (servo_spec.budget_ns > 0 && servo_time > servo_spec.budget_ns) {
      stats_.servo_overruns.record(Overrun{TaskId::servo, frame, servo_time - servo_spec.budget_ns, false});
    }
    if (mpc_ != nullptr) {
      run_mpc_slack(t);
    }
    ++stats_.minor_frames;
  }

  void run_mpc_slack(std::int64_t t)
  {
    const TaskSpec& spec = schedule_.task(TaskId::mpc);
    if ((t - t0_ns_ - spec.offset_ns) % spec.period_ns == 0) {
      ++releases_;
      const MpcRelease release = mpc_->release(t);
      if (aborted_a_job(release)) {
        stats_.mpc_cycle.record(job_time_ns_);  // the aborted job, release to abort
      }
      if (release != MpcRelease::skipped_busy) {
        job_time_ns_ = 0;
      }
    }
    if (!mpc_->busy()) {
      return;
    }
    const std::int64_t start = watch_->now_ns();
    const int used = mpc_->step(spec.budget_work_units, t + schedule_.minor_frame_ns);
    const std::int64_t slice = watch_->now_ns() - start;
    stats_.mpc_slice.record(slice);
    stats_.mpc_work_units += static_cast<std::uint64_t>(used);
    job_time_ns_ += slice;
    if (!mpc_->busy()) {
      stats_.mpc_cycle.record(job_time_ns_);
    }
  }

  Schedule schedule_;
  Servo* servo_;
  Mpc* mpc_;
  const Watch* watch_;
  std::int64_t t0_ns_;
  ScheduleStatus status_;
  std::int64_t job_time_ns_ = 0;
  std::uint64_t releases_ = 0;
  ExecutiveStats stats_;
};

}  // namespace pkc::firmware
