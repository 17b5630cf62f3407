#pragma once
// The static schedule of the cyclic executive: a minor frame (the servo period), a major frame
// (the MPC period) and the task table, all compile-time data. validate() checks what the
// executive relies on: periods and offsets on the minor-frame grid, the major frame a multiple of
// every period, the servo first in priority.

#include <array>
#include <cstdint>

namespace pkc::firmware {

enum class TaskId : std::uint8_t { servo, mpc };

struct TaskSpec {
  TaskId id = TaskId::servo;
  std::int64_t period_ns = 1'000'000;
  std::int64_t offset_ns = 0;      // release = offset + k period
  int priority = 0;                // larger runs first; the servo has the highest
  std::int64_t budget_ns = 0;      // execution-time budget per job (an overrun is recorded above it)
  int budget_work_units = 0;       // MPC: work units it may use per minor frame's slack (deterministic backend)
};

enum class ScheduleStatus : std::uint8_t {
  ok,
  bad_minor_frame,
  period_not_on_minor_grid,
  offset_not_on_minor_grid,
  major_frame_not_multiple_of_period,
  servo_not_highest_priority,
  budget_exceeds_period,
  task_table_out_of_order,   // tasks[i].id must be TaskId i
  mpc_without_work_budget,   // budget_work_units (Linux: mpc_units_per_slice) <= 0: the MPC could never run
  servo_period_mismatch,     // a task integrates or predicts with a servo period other than the minor frame
  mpc_period_mismatch,       // the MPC task's deadline period differs from its scheduled period
  plan_wait_below_first_plan, // the servo would stop for a stale plan before the first plan starts
};

struct Schedule {
  std::int64_t minor_frame_ns = 1'000'000;
  std::int64_t major_frame_ns = 100'000'000;
  std::array<TaskSpec, 2> tasks{};

  [[nodiscard]] constexpr const TaskSpec& task(TaskId id) const
  {
    return tasks[static_cast<std::size_t>(id)];
  }
  [[nodiscard]] constexpr std::int64_t frames_per_major() const { return major_frame_ns / minor_frame_ns; }

  [[nodiscard]] constexpr ScheduleStatus validate() const
  {
    if (minor_frame_ns <= 0 || major_frame_ns < minor_frame_ns || major_frame_ns % minor_frame_ns != 0) {
      return ScheduleStatus::bad_minor_frame;
    }
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const TaskSpec& t = tasks[i];
      if (t.period_ns <= 0 || t.period_ns % minor_frame_ns != 0) {
        return ScheduleStatus::period_not_on_minor_grid;
      }
      if (t.offset_ns < 0 || t.offset_ns >= t.period_ns || t.offset_ns % minor_frame_ns != 0) {
        return ScheduleStatus::offset_not_on_minor_grid;
      }
      if (major_frame_ns % t.period_ns != 0) {
        return ScheduleStatus::major_frame_not_multiple_of_period;
      }
      if (t.budget_ns > t.period_ns) {
        return ScheduleStatus::budget_exceeds_period;
      }
      if (static_cast<TaskId>(i) != t.id) {
        return ScheduleStatus::task_table_out_of_order;
      }
    }
    if (task(TaskId::servo).priority <= task(TaskId::mpc).priority || task(TaskId::servo).period_ns != minor_frame_ns) {
      return ScheduleStatus::servo_not_highest_priority;
    }
    if (task(TaskId::mpc).budget_work_units <= 0) {
      return ScheduleStatus::mpc_without_work_budget;
    }
    return ScheduleStatus::ok;
  }
};

// The tasks against the table: the servo integrates with the minor frame as h_RT, the MPC sets
// deadlines one MPC period apart and predicts with the servo's period. `mpc` may be null.
template <typename Servo, typename Mpc>
[[nodiscard]] constexpr ScheduleStatus validate_tasks(const Schedule& schedule, const Servo& servo, const Mpc* mpc)
{
  const ScheduleStatus status = schedule.validate();
  if (status != ScheduleStatus::ok) {
    return status;
  }
  if (servo.period_ns() != schedule.minor_frame_ns || (mpc != nullptr && mpc->servo_period_ns() != schedule.minor_frame_ns)) {
    return ScheduleStatus::servo_period_mismatch;
  }
  if (mpc != nullptr && mpc->period_ns() != schedule.task(TaskId::mpc).period_ns) {
    return ScheduleStatus::mpc_period_mismatch;
  }
  // The first plan is valid from the first MPC job's deadline, offset + period after the start.
  const TaskSpec& planning = schedule.task(TaskId::mpc);
  if (mpc != nullptr && servo.plan_wait_limit_ns() <= planning.offset_ns + planning.period_ns) {
    return ScheduleStatus::plan_wait_below_first_plan;
  }
  return ScheduleStatus::ok;
}

// The design card's schedule: servo every 1 ms with a 500 us budget, MPC every major frame with
// the slack of each minor frame; mpc_period_ns is configurable (100 ms by default).
constexpr Schedule default_schedule(std::int64_t mpc_period_ns = 100'000'000, int mpc_units_per_frame = 4)
{
  Schedule s;
  s.minor_frame_ns = 1'000'000;
  s.major_frame_ns = mpc_period_ns;
  s.tasks[0] = TaskSpec{TaskId::servo, 1'000'000, 0, 2, 500'000, 0};
  s.tasks[1] = TaskSpec{TaskId::mpc, mpc_period_ns, 0, 1, mpc_period_ns, mpc_units_per_frame};
  return s;
}

}  // namespace pkc::firmware
