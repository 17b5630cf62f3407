#pragma once
// The 1 kHz servo task. Per tick: read the joints, run the safety monitor, take the newest plan
// from the plan buffer (it becomes active at its start time), interpolate u (seed eq. 11a) or,
// when no plan covers now, fall back to the ASC law; step the command with the differential IK
// and the joint limits; write the targets; publish a state snapshot for the MPC.
//
// The IK runs on the commanded joint state (the drives close the joint loop, as in the seed's
// simulation); measurements feed the monitor. The monitor's stop is controlled: every joint
// decelerates within its acceleration and jerk limits, then holds; it latches. A non-finite value never
// reaches the HAL: a command is checked before it is committed, and a stop brakes from the last
// finite command.

#include "control/ik/chain_evaluation.hpp"
#include "control/pkc/nullspace_plan.hpp"
#include "firmware/buffers/triple_buffer.hpp"
#include "firmware/executive/event_log.hpp"
#include "firmware/tasks/asc_law.hpp"
#include "firmware/tasks/command_integrator.hpp"
#include "firmware/tasks/state_snapshot.hpp"
#include "firmware/tasks/timed_reference.hpp"
#include "hal/joint_interface.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace pkc::firmware {

struct ServoSettings {
  CommandSettings command;
  AscLaw fallback;                             // the law used when no plan covers now
  bool expect_plans = true;                    // false: ASC/RMRC-only runs, no staleness check
  double following_error_max = 0.05;           // rad
  double joint_limit_margin = 0.02;            // rad a reading may exceed a limit by (encoder, lag)
  // A measured joint speed above (1 + overspeed_margin) qd_max trips the monitor at once, instead
  // of only once the drive has run 0.05 rad away from the command.
  double overspeed_margin = 0.1;
  std::int64_t stale_plan_timeout_ns = 500'000'000;  // without a covering plan for this long: stop
};

enum class ServoStartStatus : std::uint8_t { ok, joints_not_ready, invalid_state };

template <int N, int M, int C, int K, typename Trajectory>
class ServoTask {
public:
  using Plan = NullspacePlan<N, K>;
  using Snapshot = StateSnapshot<N>;
  using Joints = hal::JointInterface<static_cast<std::size_t>(N)>;
  using Vec = Eigen::Matrix<double, N, 1>;
  static constexpr std::size_t kLogCapacity = 256;

  ServoTask(const RobotModel<N, M, C>& model, const TimedReference<M, Trajectory>& reference,
            const ServoSettings& settings, Joints& joints, TripleBuffer<Plan>& plans, TripleBuffer<Snapshot>& snapshots)
      : model_(&model), reference_(reference), settings_(settings), joints_(&joints), plans_(&plans), snapshots_(&snapshots)
  {
  }

  // The command starts at the measured joint positions, at rest.
  ServoStartStatus start(std::int64_t t0_ns)
  {
    if (!joints_->ready()) {
      return ServoStartStatus::joints_not_ready;
    }
    joints_->read(t0_ns, states_);
    for (int i = 0; i < N; ++i) {
      const hal::JointState& s = states_[static_cast<std::size_t>(i)];
      if (!s.valid || !std::isfinite(s.position)) {
        return ServoStartStatus::invalid_state;
      }
      cmd_.q(i) = s.position;
    }
    cmd_.qd.setZero();
    cmd_.qdd.setZero();
    t0_ns_ = t0_ns;
    mode_ = ServoMode::asc;
    stop_reason_ = StopReason::none;
    requested_stop_ = StopReason::none;
    has_active_ = false;
    has_pending_ = false;
    publish_snapshot(t0_ns);
    return ServoStartStatus::ok;
  }

  [[nodiscard]] std::int64_t period_ns() const { return settings_.command.period_ns; }
  // How long the servo runs without a covering plan before it stops (stale_plan); unbounded when
  // it expects none.
  [[nodiscard]] std::int64_t plan_wait_limit_ns() const
  {
    return settings_.expect_plans ? settings_.stale_plan_timeout_ns : std::numeric_limits<std::int64_t>::max();
  }

  // A controlled stop for a reason the servo cannot see itself (the executive's lateness
  // supervision), taken at the next tick. Called from the servo's own thread, between ticks.
  void request_stop(StopReason reason)
  {
    if (requested_stop_ == StopReason::none) {
      requested_stop_ = reason;
    }
  }

  void tick(std::int64_t t_ns)
  {
    ++ticks_;
    joints_->read(t_ns, states_);
    StopReason reason = requested_stop_ != StopReason::none ? requested_stop_ : monitor();
    take_new_plan(reason, t_ns);
    if (mode_ != ServoMode::stopping && mode_ != ServoMode::stopped) {
      if (reason == StopReason::none) {
        reason = track(t_ns);
      }
      if (reason != StopReason::none) {
        stop_reason_ = reason;
        mode_ = ServoMode::stopping;
        ++epoch_;  // plans predicted before now assume a motion this stop ends
        log_.record(t_ns, EventKind::safety_stop, static_cast<std::uint32_t>(reason));
      }
    }
    if (mode_ == ServoMode::stopping || mode_ == ServoMode::stopped) {
      brake(t_ns);
    }
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      targets_[i] = hal::JointTarget{cmd_.q(static_cast<int>(i)), cmd_.qd(static_cast<int>(i))};
    }
    joints_->write(t_ns, targets_);
    publish_snapshot(t_ns + settings_.command.period_ns);
  }

  [[nodiscard]] ServoMode mode() const { return mode_; }
  [[nodiscard]] StopReason stop_reason() const { return stop_reason_; }
  [[nodiscard]] const JointCommand<N>& command() const { return cmd_; }
  [[nodiscard]] const std::array<hal::JointTarget, static_cast<std::size_t>(N)>& targets() const { return targets_; }
  [[nodiscard]] const Vec& applied_u() const { return u_; }
  [[nodiscard]] std::uint32_t active_sequence() const { return has_active_ ? active().sequence : 0; }
  [[nodiscard]] std::int64_t active_start_ns() const { return has_active_ ? active().start_ns : -1; }
  [[nodiscard]] std::uint64_t ticks() const { return ticks_; }
  [[nodiscard]] std::uint32_t asc_fallbacks() const { return log_.total(EventKind::fallback_asc); }
  [[nodiscard]] std::uint64_t limited_joint_ticks() const { return limited_joint_ticks_; }
  // At the commanded state of the last tracking tick: |position error| and manipulability.
  [[nodiscard]] double task_position_error() const { return task_position_error_; }
  [[nodiscard]] double manipulability() const { return eval_.pinv.manipulability; }
  [[nodiscard]] const EventLog<kLogCapacity>& log() const { return log_; }

private:
  [[nodiscard]] const Plan& active() const { return plans_slots_[active_slot_]; }

  StopReason monitor()
  {
    if (!joints_->ready()) {
      return StopReason::hal_fault;
    }
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      if (joints_->health(i).fault != hal::JointFault::none) {
        return StopReason::hal_fault;
      }
    }
    for (int i = 0; i < N; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const hal::JointState& s = states_[j];
      if (!s.valid) {
        continue;  // a missed sample: the HAL counts it and faults when samples stop coming
      }
      if (!std::isfinite(s.position) || !std::isfinite(s.velocity)) {
        return StopReason::non_finite;
      }
      if (s.position > model_->q_max[j] + settings_.joint_limit_margin ||
          s.position < model_->q_min[j] - settings_.joint_limit_margin) {
        return StopReason::joint_out_of_limits;
      }
      if (std::abs(s.velocity) > (1.0 + settings_.overspeed_margin) * model_->qd_max[j]) {
        return StopReason::overspeed;
      }
      if (std::abs(s.position - cmd_.q(i)) > settings_.following_error_max) {
        return StopReason::following_error;
      }
    }
    return StopReason::none;
  }

  // At most one new plan per tick is taken; a plan with a non-finite control is a monitor trip.
  // A pending plan whose start has come is activated first: a late tick that finds the next plan
  // already published must not overwrite the one due now.
  void take_new_plan(StopReason& reason, std::int64_t t_ns)
  {
    if (!plans_->update()) {
      return;
    }
    activate_due(t_ns);
    const Plan& incoming = plans_->front();
    if (!incoming.controls_finite()) {
      reason = reason == StopReason::none ? StopReason::non_finite : reason;
      return;
    }
    if (incoming.servo_epoch != epoch_) {
      // Planned from a state before a stop; the MPC task drops it too once it sees the new epoch.
      log_.record(t_ns, EventKind::plan_of_earlier_epoch, incoming.sequence);
      return;
    }
    plans_slots_[1 - active_slot_] = incoming;
    has_pending_ = true;
  }

  void activate_due(std::int64_t t_ns)
  {
    if (has_pending_ && plans_slots_[1 - active_slot_].start_ns <= t_ns) {
      active_slot_ = 1 - active_slot_;
      has_pending_ = false;
      has_active_ = true;
      log_.record(t_ns, EventKind::plan_activated, active().sequence);
    }
  }

  StopReason track(std::int64_t t_ns)
  {
    activate_due(t_ns);
    const bool covered = has_active_ && active().covers(t_ns);
    Derivatives derivatives = settings_.command.level == IkLevel::acceleration ? Derivatives::first_order : Derivatives::none;
    if (!covered) {
      if (mode_ == ServoMode::plan) {
        log_.record(t_ns, EventKind::fallback_asc, active().sequence);
      }
      mode_ = ServoMode::asc;
      const std::int64_t covered_until = has_active_ ? active().end_ns() : t0_ns_;
      if (settings_.expect_plans && t_ns - covered_until > settings_.stale_plan_timeout_ns) {
        return StopReason::stale_plan;
      }
      if (settings_.fallback.needs() == Derivatives::first_order) {
        derivatives = Derivatives::first_order;
      }
    } else {
      mode_ = ServoMode::plan;
    }
    if (evaluate_chain(*model_, cmd_.q, settings_.command.pseudo_inverse, derivatives, eval_) ==
        PseudoInverseStatus::singular) {
      return StopReason::singular;  // J# would be the previous tick's: finite, and wrong
    }
    u_ = covered ? interpolate(active(), t_ns) : settings_.fallback.control(*model_, eval_);  // seed eq. (11a)
    const TaskReference<M> ref = reference_.at(t_ns);
    task_position_error_ = (ref.pose.position - eval_.pose.position).norm();
    int limited = 0;
    const JointCommand<N> next = next_command(*model_, eval_, cmd_, ref, u_, settings_.command, &limited);
    if (!u_.allFinite() || !all_finite(next)) {
      return StopReason::non_finite;
    }
    limited_joint_ticks_ += limited > 0 ? 1U : 0U;
    cmd_ = next;
    return StopReason::none;
  }

  void brake(std::int64_t t_ns)
  {
    cmd_ = braking_command(*model_, cmd_, static_cast<double>(settings_.command.period_ns) * 1e-9);
    if (mode_ == ServoMode::stopping && at_rest(*model_, cmd_)) {
      mode_ = ServoMode::stopped;
      log_.record(t_ns, EventKind::stopped, static_cast<std::uint32_t>(stop_reason_));
    }
  }

  void publish_snapshot(std::int64_t t_ns)
  {
    Snapshot& s = snapshots_->back();
    s.t_ns = t_ns;
    s.command = cmd_;
    s.mode = mode_;
    s.tick = ticks_;
    s.servo_epoch = epoch_;
    snapshots_->publish();
  }

  const RobotModel<N, M, C>* model_;
  TimedReference<M, Trajectory> reference_;
  ServoSettings settings_;
  Joints* joints_;
  TripleBuffer<Plan>* plans_;
  TripleBuffer<Snapshot>* snapshots_;

  std::array<hal::JointState, static_cast<std::size_t>(N)> states_{};
  std::array<hal::JointTarget, static_cast<std::size_t>(N)> targets_{};
  ChainEvaluation<N, M> eval_;
  JointCommand<N> cmd_;
  Vec u_ = Vec::Zero();
  std::array<Plan, 2> plans_slots_{};  // active and pending
  std::size_t active_slot_ = 0;
  bool has_active_ = false;
  bool has_pending_ = false;
  ServoMode mode_ = ServoMode::asc;
  StopReason stop_reason_ = StopReason::none;
  StopReason requested_stop_ = StopReason::none;
  std::int64_t t0_ns_ = 0;
  std::uint64_t ticks_ = 0;
  std::uint32_t epoch_ = 0;  // controlled stops begun
  std::uint64_t limited_joint_ticks_ = 0;
  double task_position_error_ = 0.0;
  EventLog<kLogCapacity> log_;
};

}  // namespace pkc::firmware
