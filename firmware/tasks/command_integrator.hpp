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
  Eigen::Matrix<double, N, 1> qdd = Eigen::Matrix<double, N, 1>::Zero();  // of the step that led here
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

// The accelerations the next step may take: within qdd_max = a of zero and within dqdd =
// qddd_max h of the last step's qdd (with dqdd infinite, the whole range). Never empty while
// |qdd| <= a and dqdd > 0.
struct AccelerationWindow {
  double lo;
  double hi;
};

inline AccelerationWindow acceleration_window(double qdd, double a, double dqdd)
{
  const double hi = std::min(qdd + dqdd, a);
  return {std::min(std::max(qdd - dqdd, -a), hi), hi};
}

// Velocity change while the acceleration a ramps to zero at the jerk limit, dqdd = qddd_max h per
// step, the step reaching zero included: h (|a| - dqdd) + h (|a| - 2 dqdd) + ... towards sign(a).
// Zero without a jerk limit (dqdd infinite).
inline double ramp_out_velocity(double a, double dqdd, double h)
{
  const double x = std::abs(a);
  const double steps = std::ceil(x / dqdd) - 1.0;  // ramp steps with a non-zero acceleration
  const double change = steps > 0.0 ? h * (steps * x - dqdd * steps * (steps + 1.0) / 2.0) : 0.0;
  return a < 0.0 ? -change : change;
}

// The largest x in [lo, hi] where `holds` is true, for a predicate true from lo up to some x* and
// false beyond it; lo if it fails there too. Bisection until the bracket is `resolution` wide,
// cannot be halved in floating point, or has been halved 64 times: a bound on the servo's work
// per joint wherever the boundary lies (near zero, halving to the last bit would take a thousand).
template <typename Holds>
double largest_where(double lo, double hi, double resolution, const Holds& holds)
{
  if (holds(hi)) {
    return hi;
  }
  if (!holds(lo)) {
    return lo;
  }
  double below = lo;
  double above = hi;
  for (int k = 0; k < 64 && above - below > resolution; ++k) {
    const double mid = 0.5 * (below + above);
    if (mid <= below || mid >= above) {
      break;
    }
    if (holds(mid)) {
      below = mid;
    } else {
      above = mid;
    }
  }
  return below;
}

// The largest acceleration in [lo, hi] for the next step from speed qd after which a ramp out at
// the jerk limit ends at a speed qd + h a + ramp_out_velocity(a) <= target; lo if none does. That
// end speed increases with a (slope h (1 + ramp steps)), so bisection finds it.
inline double largest_acceleration_ending_below(double qd, double lo, double hi, double target, double dqdd, double h)
{
  return largest_where(lo, hi, 0.0, [&](double a) { return qd + h * a + ramp_out_velocity(a, dqdd, h) <= target; });
}

// How far a joint moving at speed v (towards a limit: positive) with acceleration a gets before it
// stands still, stopping time-optimally at jerk J within the acceleration limit A, in continuous
// time: the acceleration ramps to -A (or to the switching curve v = a^2 / 2J), holds, and ramps
// out to rest. Zero when the joint moves away and does not turn back. The discrete stop of
// stopping_speed() travels no farther: its switching curve lies a h / 2 below the continuous one
// (checked on random states in the tests), so this is the braking bound's stopping distance.
inline double jerk_limited_stop_distance(double v, double a, double A, double J)
{
  const auto distance = [](double v0, double a0, double jerk, double t) {
    return v0 * t + 0.5 * a0 * t * t + jerk * t * t * t / 6.0;
  };
  // From v >= 0: the forward excursion.
  const auto forward = [&](double v0, double a0) {
    if (a0 < 0.0 && v0 < a0 * a0 / (2.0 * J)) {
      // Below the switching curve: release at once; the speed reaches zero on the way.
      const double t = (-a0 - std::sqrt(std::max(a0 * a0 - 2.0 * J * v0, 0.0))) / J;
      return distance(v0, a0, J, t);
    }
    const double t1 = (a0 + A) / J;
    const double v1 = v0 + (a0 * a0 - A * A) / (2.0 * J);
    const double v_ramp = A * A / (2.0 * J);
    if (v1 >= v_ramp) {  // trapezoid: ramp to -A, hold until the ramp out ends at rest, ramp out
      return distance(v0, a0, -J, t1) + (v1 * v1 - v_ramp * v_ramp) / (2.0 * A) + A * A * A / (6.0 * J * J);
    }
    const double peak = std::sqrt(J * v0 + 0.5 * a0 * a0);  // triangle: the deceleration peaks below A
    const double t_down = (a0 + peak) / J;
    const double t_up = peak / J;
    return distance(v0, a0, -J, t_down) + distance(peak * peak / (2.0 * J), -peak, J, t_up);
  };
  if (v >= 0.0) {
    return forward(v, a);
  }
  if (a <= 0.0 || -v >= a * a / (2.0 * J)) {
    return 0.0;  // stops before the acceleration towards the limit turns it
  }
  // Moving away but accelerating back faster than a stop can absorb: it turns, then stops. Counted
  // from the turn, not from here, so the way back to here (a few micro-radians) is counted twice.
  const double t_turn = (a - std::sqrt(a * a + 2.0 * J * v)) / J;
  const double t_ramp = a / J;
  return distance(v, a, -J, t_ramp) - distance(v, a, -J, t_turn) + forward(v + a * a / (2.0 * J), 0.0);
}

// Whether the step to speed qd (acceleration (qd - v) / h) leaves the joint able to stop within
// `room` at the jerk limit: h qd + stop distance <= room - margin. A joint at rest may stay at
// rest wherever it is (closer to the limit than the margin, too).
inline bool stops_within(double qd, double v, double room, double margin, double A, double J, double h)
{
  return h * qd + jerk_limited_stop_distance(qd, (qd - v) / h, A, J) <= std::max(room - margin, 0.0);
}

// Speeds closer than this are one for the braking bound's bisection: far below any speed the
// drives resolve, reached in about 40 halvings of the jerk window.
inline constexpr double kBrakingSpeedResolution = 1e-12;

// The largest speed in [lo, hi] after which the joint can still stop within `room` at the jerk
// limit; lo if no speed can (the distance grows with qd: both the speed and the acceleration do,
// so the speeds that can form an interval from lo).
inline double jerk_braking_speed(double v, double lo, double hi, double room, double margin, double A, double J,
                                 double h)
{
  return largest_where(lo, hi, kBrakingSpeedResolution,
                       [&](double qd) { return stops_within(qd, v, room, margin, A, J, h); });
}

// The tracking bound keeps this much more room than the continuous stop needs: the discrete
// stop's switching curve lies about A h / 2 below the continuous one, which shifts the stop by up
// to that speed over the 2 A / J of its ramps. Moving towards the limit the discrete stop never
// needs it; it covers a joint moving away while accelerating back, where the two models part by
// up to a quarter of it in one step.
inline double jerk_braking_margin(double A, double J, double h) { return A * A * h / J; }

// Room beyond which no speed within qd_max and no acceleration within A needs the jerk-aware
// braking bound (the distance grows with both).
inline double jerk_braking_reach(double qd_max, double A, double J, double h)
{
  return h * qd_max + jerk_limited_stop_distance(qd_max, A, A, J) + jerk_braking_margin(A, J, h);
}

// The new speed, at most as far from qd as `wanted`, from which the joint can still level off at
// |qd| <= qd_max within the jerk limit: approaching qd_max at full acceleration, the acceleration
// must start to ramp out before the speed gets there (libfranka's limitRate caps it by the same
// reasoning in continuous time). `window` is the step's acceleration window. The state
// qd + ramp_out_velocity(qdd) within +-qd_max is kept from step to step: ramping out at the jerk
// limit stays on it.
inline double level_off_speed(double qd, double wanted, AccelerationWindow window, double qd_max, double dqdd, double h)
{
  const double a = (wanted - qd) / h;
  const double end_speed = qd + h * a + ramp_out_velocity(a, dqdd, h);
  if (end_speed > qd_max) {
    return qd + h * largest_acceleration_ending_below(qd, window.lo, a, qd_max, dqdd, h);
  }
  if (end_speed < -qd_max) {  // the mirror image: -qd, -a
    return qd - h * largest_acceleration_ending_below(-qd, -window.hi, -a, qd_max, dqdd, h);
  }
  return wanted;
}

// Per joint, in the order of libfranka's limitRate: the jerk limit on the change of qdd and the
// acceleration limit on the change of qd (both as a window on the new qd, so that a step no limit
// touches keeps its qd bit for bit), the speed from which qd_max can be approached within the
// jerk limit, then the speed from which a jerk-limited stop still ends before the position limit
// (within the jerk window), then the velocity limit tightened so that the joint can brake at its
// acceleration limit to a standstill at its position limit, then the position limit itself (a
// guard against rounding). Position comes first: where the last two cut the speed, the step may
// exceed the jerk limit, never the acceleration limit. Returns the number of joints whose value
// was changed.
template <int N, int M, int C>
int apply_joint_limits(const RobotModel<N, M, C>& model, const JointCommand<N>& from, double h, JointCommand<N>& to)
{
  int limited = 0;
  for (int i = 0; i < N; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double a = model.qdd_max[j];
    const double q = from.q(i);
    const double dqdd = model.qddd_max[j] * h;
    const AccelerationWindow window = acceleration_window(from.qdd(i), a, dqdd);
    const double room_up = std::max(0.0, model.q_max[j] - q);
    const double room_down = std::max(0.0, q - model.q_min[j]);
    const double v_hi = std::min(model.qd_max[j], braking_speed_limit(a, h, room_up));
    const double v_lo = std::max(-model.qd_max[j], -braking_speed_limit(a, h, room_down));
    double qd = std::clamp(to.qd(i), from.qd(i) + h * window.lo, from.qd(i) + h * window.hi);
    if (!std::isinf(dqdd)) {
      qd = level_off_speed(from.qd(i), qd, window, model.qd_max[j], dqdd, h);
      const double J = model.qddd_max[j];
      if (std::min(room_up, room_down) < jerk_braking_reach(model.qd_max[j], a, J, h)) {
        const double margin = jerk_braking_margin(a, J, h);
        const double v = from.qd(i);
        const double lo = v + h * window.lo;
        const double hi = v + h * window.hi;
        if (qd > lo) {
          qd = jerk_braking_speed(v, lo, qd, room_up, margin, a, J, h);
        }
        if (qd < hi) {  // the mirror image
          qd = -jerk_braking_speed(-v, -hi, -qd, room_down, margin, a, J, h);
        }
      }
    }
    qd = std::clamp(qd, v_lo, v_hi);
    // A joint already beyond a limit (the monitor tolerates a reading slightly outside) is not
    // pulled back in one step, which would command the whole overshoot as one step's speed: the
    // bounds above let it move only inwards, within its limits.
    const double q_lo = std::min(model.q_min[j], q);
    const double q_hi = std::max(model.q_max[j], q);
    double q_next = q + h * qd;
    if (q_next > q_hi || q_next < q_lo) {
      q_next = std::clamp(q_next, q_lo, q_hi);
      qd = (q_next - q) / h;
    }
    limited += qd != to.qd(i) ? 1 : 0;
    to.qd(i) = qd;
    to.qdd(i) = (qd - from.qd(i)) / h;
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

// One step of the controlled stop for one joint at (qd, qdd), returning the new qd: to standstill
// with zero acceleration, the acceleration changing by at most dqdd per step and bounded by a.
// Bang-bang on the jerk with the switching curve in its discrete form: the new acceleration puts
// the state on the curve qd' + ramp_out_velocity(qdd') = 0 when it can, else brakes or releases
// at the jerk limit; on the curve the ramp out ends at rest. The speed may change sign on the way
// (a joint reversing under a large deceleration cannot stop at once within the jerk limit).
inline double stopping_speed(double qd, double qdd, double a, double dqdd, double h)
{
  const AccelerationWindow window = acceleration_window(qdd, a, dqdd);
  const double landing = -qd / h;
  if (landing >= window.lo && landing <= window.hi && std::abs(landing) <= dqdd) {
    return 0.0;  // at rest after this step, and able to drop the acceleration to zero next
  }
  return qd + h * largest_acceleration_ending_below(qd, window.lo, window.hi, 0.0, dqdd, h);
}

// The controlled stop: every joint to standstill within its acceleration and jerk limits, then
// hold. Position first: where the jerk-limited stop would not end before the position limit (a
// stop begun from a state tracking did not produce, nearer the limit than its bound allows), the
// joint brakes harder, within its acceleration limit. A stop begun from any state tracking left
// keeps the jerk limit all the way (its bound keeps the room the stop needs). Without a jerk
// limit each joint decelerates at its acceleration limit from the first step.
template <int N, int M, int C>
JointCommand<N> braking_command(const RobotModel<N, M, C>& model, const JointCommand<N>& cmd, double h)
{
  JointCommand<N> next;
  for (int i = 0; i < N; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double a = model.qdd_max[j];
    const double v = cmd.qd(i);
    double qd = 0.0;
    if (std::isinf(model.qddd_max[j])) {
      qd = v - std::clamp(v, -a * h, a * h);
    } else {
      const double J = model.qddd_max[j];
      qd = stopping_speed(v, cmd.qdd(i), a, J * h, h);
      const double room_up = std::max(0.0, model.q_max[j] - cmd.q(i));
      const double room_down = std::max(0.0, cmd.q(i) - model.q_min[j]);
      if (!stops_within(qd, v, room_up, 0.0, a, J, h) || !stops_within(-qd, -v, room_down, 0.0, a, J, h)) {
        qd = std::clamp(qd, -braking_speed_limit(a, h, room_down), braking_speed_limit(a, h, room_up));
        qd = std::clamp(qd, v - a * h, v + a * h);
      }
    }
    next.qd(i) = qd;
    next.qdd(i) = (qd - v) / h;
    next.q(i) = std::clamp(cmd.q(i) + h * qd, std::min(model.q_min[j], cmd.q(i)), std::max(model.q_max[j], cmd.q(i)));
  }
  return next;
}

// At rest and staying there: no speed, and no acceleration left for a jerk limit to ramp out
// (without a jerk limit the braking step after a zero speed holds whatever the last step was).
template <int N, int M, int C>
bool at_rest(const RobotModel<N, M, C>& model, const JointCommand<N>& c)
{
  for (int i = 0; i < N; ++i) {
    const bool ramping = !std::isinf(model.qddd_max[static_cast<std::size_t>(i)]) && c.qdd(i) != 0.0;
    if (c.qd(i) != 0.0 || ramping) {
      return false;
    }
  }
  return true;
}

template <int N>
bool all_finite(const JointCommand<N>& c)
{
  return c.q.allFinite() && c.qd.allFinite() && c.qdd.allFinite();
}

}  // namespace pkc::firmware
