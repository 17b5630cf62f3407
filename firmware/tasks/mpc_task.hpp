#pragma once
// The MPC task, once per major frame (seed Fig. 1b): at its release it takes the servo's latest
// state snapshot, predicts the state at the next major-frame boundary by forward Euler with the
// control the servo is applying (the same command step the servo runs), lets the planner solve
// the horizon that starts there while the servo executes the current plan, and publishes the plan
// stamped valid-from that boundary, which is also the job's deadline.
//
// All work is done in step(n) slices of n work units (prediction: a fixed number of Euler steps
// per unit; planning: the planner's units), so the deterministic backend can run it in the slack
// of minor frames and the real-time backend between deadline checks, with the same logic.
//
// No plan for a frame (planner failure, a non-finite plan, a missed deadline): the servo keeps
// the previous plan while it covers the time, then falls back to ASC. Overrun policy: a job not
// done at its deadline is a deadline miss and the release that finds it still running is skipped;
// the job may finish late, but its plan (valid from a time already past, predicted from a state
// the arm has left) is discarded and the lateness recorded; a job still running at the release
// after that is aborted and the new job started.

#include "control/ik/chain_evaluation.hpp"
#include "control/pkc/nullspace_plan.hpp"
#include "firmware/buffers/triple_buffer.hpp"
#include "firmware/executive/event_log.hpp"
#include "firmware/executive/overrun_log.hpp"
#include "firmware/tasks/command_integrator.hpp"
#include "firmware/tasks/mpc_release.hpp"
#include "firmware/tasks/planner.hpp"
#include "firmware/tasks/servo_task.hpp"
#include "firmware/tasks/state_snapshot.hpp"
#include "firmware/tasks/timed_reference.hpp"

#include <cstdint>
#include <type_traits>

namespace pkc::firmware {

struct MpcTaskSettings {
  std::int64_t period_ns = 100'000'000;  // major frame
  int prediction_steps_per_unit = 10;    // Euler steps of the initial-state prediction per work unit
};

template <int N, int M, int C, int K, typename Planner, typename Trajectory>
  requires NullspacePlanner<Planner, N, K>
class MpcTask {
public:
  using Plan = NullspacePlan<N, K>;
  using Snapshot = StateSnapshot<N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  static constexpr std::size_t kLogCapacity = 256;
  static constexpr std::size_t kOverrunCapacity = 64;

  // `servo` must be the servo's settings: the prediction mirrors its command step and fallback.
  MpcTask(const RobotModel<N, M, C>& model, const TimedReference<M, Trajectory>& reference,
          const ServoSettings& servo, const MpcTaskSettings& settings, Planner& planner,
          TripleBuffer<Plan>& plans, TripleBuffer<Snapshot>& snapshots)
      : model_(&model), reference_(reference), servo_(servo), settings_(settings), planner_(&planner),
        plans_(&plans), snapshots_(&snapshots)
  {
  }

  MpcRelease release(std::int64_t t_ns)
  {
    MpcRelease outcome = MpcRelease::started;
    if (phase_ != Phase::idle) {
      if (!missed_) {
        missed_ = true;
        log_.record(t_ns, EventKind::mpc_deadline_miss, job_cycle_);
        log_.record(t_ns, EventKind::mpc_release_skipped, cycle_);
        note_no_plan(t_ns);                          // the late job's frame
        note_no_plan(t_ns + settings_.period_ns);    // the skipped release's frame
        ++cycle_;  // the skipped release's cycle
        return MpcRelease::skipped_busy;
      }
      log_.record(t_ns, EventKind::mpc_aborted, job_cycle_);
      overruns_.record(Overrun{TaskId::mpc, job_cycle_, t_ns - deadline_ns_, true});
      phase_ = Phase::idle;
      outcome = MpcRelease::aborted_and_started;
    }
    snapshots_->update();
    const Snapshot& s = snapshots_->front();
    job_cycle_ = cycle_++;
    if (s.mode == ServoMode::stopping || s.mode == ServoMode::stopped) {
      // A stopped servo has dropped its plans: after a restart it follows none of them.
      last_ = Plan{};
      previous_ = Plan{};
      return outcome == MpcRelease::aborted_and_started ? MpcRelease::aborted_servo_stopped : MpcRelease::servo_stopped;
    }
    // Stopped and restarted between two releases: the servo dropped every plan of the earlier
    // epoch, those it held and those published since, so the prediction must not follow them.
    if (last_.servo_epoch != s.servo_epoch) {
      last_ = Plan{};
    }
    if (previous_.servo_epoch != s.servo_epoch) {
      previous_ = Plan{};
    }
    job_epoch_ = s.servo_epoch;
    predicted_ = s.command;
    predicted_t_ns_ = s.t_ns;
    deadline_ns_ = t_ns + settings_.period_ns;
    missed_ = false;
    phase_ = Phase::predicting;
    return outcome;
  }

  // Runs up to `units` work units; `slice_end_ns` is when this slice ends (the completion time if
  // the job completes in it), as a backend that schedules slices knows in advance. Returns the
  // units used.
  int step(int units, std::int64_t slice_end_ns)
  {
    return step(units, [slice_end_ns] { return slice_end_ns; });
  }

  // The same, for a backend that can only read the time once the job completes: `now()` returns
  // the task time in ns and is called at completion only.
  template <typename Clock>
    requires std::is_invocable_r_v<std::int64_t, Clock>
  int step(int units, Clock now)
  {
    int used = 0;
    while (used < units && phase_ != Phase::idle) {
      ++used;
      if (phase_ == Phase::predicting) {
        predict(settings_.prediction_steps_per_unit);
        continue;
      }
      const PlannerStatus status = planner_->step(1);
      if (status != PlannerStatus::running) {
        finish(status, now());
      }
    }
    return used;
  }

  // Whether the snapshot of the servo's tick at t_ns (or a later one) is there to be released on;
  // a backend whose servo may run late checks this before release(t_ns). The tick at t publishes
  // the state it commanded for t + h.
  [[nodiscard]] bool snapshot_ready(std::int64_t t_ns)
  {
    snapshots_->update();
    return snapshots_->front().t_ns >= t_ns + servo_.command.period_ns;
  }

  [[nodiscard]] bool busy() const { return phase_ != Phase::idle; }
  [[nodiscard]] std::int64_t period_ns() const { return settings_.period_ns; }
  [[nodiscard]] std::int64_t servo_period_ns() const { return servo_.command.period_ns; }
  [[nodiscard]] std::uint32_t cycles() const { return cycle_; }
  [[nodiscard]] std::uint32_t plans_published() const { return sequence_; }
  [[nodiscard]] const Plan& last_published() const { return last_; }
  [[nodiscard]] const MpcSnapshot<N>& last_prediction() const { return start_; }
  [[nodiscard]] std::uint32_t previous_plan_fallbacks() const { return log_.total(EventKind::fallback_previous_plan); }
  [[nodiscard]] std::uint32_t deadline_misses() const { return log_.total(EventKind::mpc_deadline_miss); }
  [[nodiscard]] const EventLog<kLogCapacity>& log() const { return log_; }
  [[nodiscard]] const OverrunLog<kOverrunCapacity>& overruns() const { return overruns_; }

private:
  enum class Phase : std::uint8_t { idle, predicting, planning };

  // The plan the servo follows at t by its own rule (ServoTask::activate_due): every published
  // plan from its first tick at or after start_ns, the one before until then. Not the plan the
  // snapshot names: a plan published just after the boundary tick, or a release on the snapshot
  // before it, still takes over at the boundary or one tick later.
  [[nodiscard]] const Plan& plan_at(std::int64_t t_ns) const { return last_.start_ns <= t_ns ? last_ : previous_; }

  // Whether the servo follows a plan at t (else it applies its ASC fallback).
  [[nodiscard]] bool on_plan(std::int64_t t_ns) const { return plan_at(t_ns).covers(t_ns); }

  // The servo's control at t as the servo itself will choose it (ServoTask::track).
  Vec applied_control(std::int64_t t_ns, const ChainEvaluation<N, M>& eval) const
  {
    if (on_plan(t_ns)) {
      return interpolate(plan_at(t_ns), t_ns);  // seed eq. (11a)
    }
    return servo_.fallback.control(*model_, eval);
  }

  [[nodiscard]] Derivatives derivatives_at(std::int64_t t_ns) const
  {
    if (servo_.command.level == IkLevel::acceleration || (!on_plan(t_ns) && servo_.fallback.needs() == Derivatives::first_order)) {
      return Derivatives::first_order;
    }
    return Derivatives::none;
  }

  // Seed Section IV-E: the initial state of the next horizon by Euler forward integration with
  // the currently applied control.
  void predict(int steps)
  {
    const std::int64_t h = servo_.command.period_ns;
    for (int s = 0; s < steps && predicted_t_ns_ < deadline_ns_; ++s) {
      if (!evaluate_predicted_chain(predicted_t_ns_)) {
        return;
      }
      const Vec u = applied_control(predicted_t_ns_, eval_);
      predicted_ = next_command(*model_, eval_, predicted_, reference_.at(predicted_t_ns_), u, servo_.command, nullptr);
      predicted_t_ns_ += h;
    }
    if (predicted_t_ns_ >= deadline_ns_) {
      if (!evaluate_predicted_chain(deadline_ns_)) {
        return;
      }
      start_.t_ns = deadline_ns_;
      start_.state = predicted_;
      start_.u_applied = applied_control(deadline_ns_, eval_);
      start_.cycle = job_cycle_;
      planner_->begin(start_, deadline_ns_);
      phase_ = Phase::planning;
    }
  }

  // The chain at the predicted state, with the derivatives the servo needs at t. The servo stops at
  // a singular configuration (StopReason::singular); a prediction that reaches one has no J# to
  // follow, so the job ends there without a plan and this returns false.
  bool evaluate_predicted_chain(std::int64_t t_ns)
  {
    if (evaluate_chain(*model_, predicted_.q, servo_.command.pseudo_inverse, derivatives_at(t_ns), eval_) !=
        PseudoInverseStatus::singular) {
      return true;
    }
    phase_ = Phase::idle;
    log_.record(predicted_t_ns_, EventKind::mpc_failed, job_cycle_);
    note_no_plan(deadline_ns_);
    return false;
  }

  void finish(PlannerStatus status, std::int64_t now_ns)
  {
    phase_ = Phase::idle;
    if (missed_) {
      overruns_.record(Overrun{TaskId::mpc, job_cycle_, now_ns - deadline_ns_, false});
      return;  // no-plan bookkeeping was done at the deadline
    }
    if (now_ns > deadline_ns_) {
      // Done after the deadline but before a release noticed (a backend that checks the clock only
      // between slices): the plan would start in the past, so it is discarded like a missed one.
      log_.record(now_ns, EventKind::mpc_deadline_miss, job_cycle_);
      overruns_.record(Overrun{TaskId::mpc, job_cycle_, now_ns - deadline_ns_, false});
      note_no_plan(deadline_ns_);
      return;
    }
    const Plan& plan = planner_->plan();
    if (status == PlannerStatus::failed) {
      log_.record(now_ns, EventKind::mpc_failed, job_cycle_);
      note_no_plan(deadline_ns_);
      return;
    }
    if (!valid(plan)) {
      log_.record(now_ns, EventKind::mpc_invalid_plan, job_cycle_);
      note_no_plan(deadline_ns_);
      return;
    }
    previous_ = last_;
    last_ = plan;
    last_.sequence = ++sequence_;
    last_.servo_epoch = job_epoch_;
    plans_->write(last_);
    log_.record(now_ns, EventKind::plan_published, last_.sequence);
  }

  [[nodiscard]] bool valid(const Plan& plan) const
  {
    return plan.node_count > 0 && plan.node_count <= K && plan.start_ns == deadline_ns_ && plan.node_spacing_ns > 0 &&
           plan.controls_finite();
  }

  // The frame starting at t_ns gets no new plan: the previous one carries on while it covers.
  void note_no_plan(std::int64_t t_ns)
  {
    if (last_.covers(t_ns)) {
      log_.record(t_ns, EventKind::fallback_previous_plan, last_.sequence);
    }
  }

  const RobotModel<N, M, C>* model_;
  TimedReference<M, Trajectory> reference_;
  ServoSettings servo_;
  MpcTaskSettings settings_;
  Planner* planner_;
  TripleBuffer<Plan>* plans_;
  TripleBuffer<Snapshot>* snapshots_;

  ChainEvaluation<N, M> eval_;
  Phase phase_ = Phase::idle;
  bool missed_ = false;
  std::uint32_t cycle_ = 0;
  std::uint32_t job_cycle_ = 0;
  std::uint32_t job_epoch_ = 0;  // the servo epoch of the snapshot the job predicts from
  std::uint32_t sequence_ = 0;
  std::int64_t deadline_ns_ = 0;
  JointCommand<N> predicted_;
  std::int64_t predicted_t_ns_ = 0;
  MpcSnapshot<N> start_;
  Plan last_;      // the last published plan
  Plan previous_;  // the one published before it
  EventLog<kLogCapacity> log_;
  OverrunLog<kOverrunCapacity> overruns_;
};

}  // namespace pkc::firmware
