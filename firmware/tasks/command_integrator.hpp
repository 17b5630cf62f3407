#pragma once
// One servo period of the joint command: differential IK at the commanded state (seed eq. 1 on
// velocity level, eq. 2 on acceleration level), then the joint limits, then forward Euler. The
// servo and the MPC's initial-state prediction both step the command with this function, so the
// prediction reproduces what the servo will do, bit for bit, when nothing intervenes.

#include "control/ik/differential_ik.hpp"
#include "control/robot_model.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pkc::firmware {

enum class IkLevel : std::uint8_t { velocity, acceleration };

struct CommandSettings {
  IkLevel level = IkLevel::velocity;
  IkGains gains;
  PseudoInverseSettings pseudo_inverse;
  std::int64_t period_ns = 1'000'000;  // h_RT
};

template <int N>
struct JointCommand {
  Eigen::Matrix<double, N, 1> q = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, 1> qd = Eigen::Matrix<double, N, 1>::Zero();
};

// Largest speed towards a limit `room` away from which the joint, stepping q += h qd and
// braking by qdd_max h per step, still stops in time: v <= sqrt(2 a room) - a h / 2. (The step
// sequence's braking distance is at most v^2 / (2a) + v h / 2 + a h^2 / 8; this bound makes that
// <= room.) Along a braking run at the bound, the next step's bound is exactly a h lower, so the
// bound never demands more than the acceleration limit, and h v <= room always holds.
inline double braking_speed_limit(double a, double h, double room)
{
  return std::max(0.0, std::sqrt(2.0 * a * room) - 0.5 * a * h);
}

// Per joint: the acceleration limit on the change of qd, then the velocity limit tightened so
// that the joint can still brake to a standstill at its position limit, then the position limit
// itself (a guard against rounding). Returns the number of joints whose value was changed.
template <int N, int M, int C>
int apply_joint_limits(const RobotModel<N, M, C>& model, const JointCommand<N>& from, double h, JointCommand<N>& to)
{
  int limited = 0;
  for (int i = 0; i < N; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double a = model.qdd_max[j];
    const double q = from.q(i);
    const double dv = a * h;
    const double room_up = std::max(0.0, model.q_max[j] - q);
    const double room_down = std::max(0.0, q - model.q_min[j]);
    const double v_hi = std::min(model.qd_max[j], braking_speed_limit(a, h, room_up));
    const double v_lo = std::max(-model.qd_max[j], -braking_speed_limit(a, h, room_down));
    double qd = std::clamp(to.qd(i), from.qd(i) - dv, from.qd(i) + dv);
    qd = std::clamp(qd, v_lo, v_hi);
    double q_next = q + h * qd;
    if (q_next > model.q_max[j] || q_next < model.q_min[j]) {
      q_next = std::clamp(q_next, model.q_min[j], model.q_max[j]);
      qd = (q_next - q) / h;
    }
    limited += qd != to.qd(i) ? 1 : 0;
    to.qd(i) = qd;
    to.q(i) = q_next;
  }
  return limited;
}

// `eval` is the chain at cmd.q (with first-order derivatives on acceleration level, for Jdot).
template <int N, int M, int C>
JointCommand<N> next_command(const RobotModel<N, M, C>& model, const ChainEvaluation<N, M>& eval,
                             const JointCommand<N>& cmd, const TaskReference<M>& ref,
                             const Eigen::Matrix<double, N, 1>& u, const CommandSettings& settings,
                             int* limited_joints)
{
  const double h = static_cast<double>(settings.period_ns) * 1e-9;
  JointCommand<N> next;
  if (settings.level == IkLevel::velocity) {
    next.qd = velocity_ik(eval, ref, u, settings.gains);  // seed eq. (1)
  } else {
    next.qd = cmd.qd + h * acceleration_ik(eval, cmd.qd, ref, u, settings.gains);  // seed eq. (2)
  }
  const int limited = apply_joint_limits(model, cmd, h, next);
  if (limited_joints != nullptr) {
    *limited_joints = limited;
  }
  return next;
}

// Decelerate every joint within its acceleration limit towards standstill, then hold.
template <int N, int M, int C>
JointCommand<N> braking_command(const RobotModel<N, M, C>& model, const JointCommand<N>& cmd, double h)
{
  JointCommand<N> next;
  for (int i = 0; i < N; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double dv = model.qdd_max[j] * h;
    next.qd(i) = cmd.qd(i) - std::clamp(cmd.qd(i), -dv, dv);
    next.q(i) = std::clamp(cmd.q(i) + h * next.qd(i), model.q_min[j], model.q_max[j]);
  }
  return next;
}

template <int N>
bool all_finite(const JointCommand<N>& c)
{
  return c.q.allFinite() && c.qd.allFinite();
}

}  // namespace pkc::firmware
