// The joint limits of the command integrator: jerk, acceleration and braking bound while
// tracking, and the jerk-limited controlled stop (Panda data: shared/spec/robots.md; planar4 has
// no jerk limit).

#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "firmware/tasks/command_integrator.hpp"
#include "optim/splitmix64.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace pkc::firmware {
namespace {

constexpr double h = 1e-3;
constexpr models::Panda panda = models::panda();
constexpr models::Planar4 planar = models::planar4();

// Mid-range: far from every position limit, so that no braking bound acts.
JointCommand<7> panda_at_rest()
{
  JointCommand<7> c;
  for (int i = 0; i < 7; ++i) {
    const auto j = static_cast<std::size_t>(i);
    c.q(i) = 0.5 * (panda.q_min[j] + panda.q_max[j]);
  }
  return c;
}

TEST(JointLimits, AVelocityStepRampsTheAccelerationAtTheJerkLimitUpToTheAccelerationLimit)
{
  JointCommand<7> cmd = panda_at_rest();
  for (int k = 1; k <= 5; ++k) {
    JointCommand<7> next = cmd;
    next.qd(1) = 1.0;  // joint 2: qdd_max 7.5, qddd_max 3750, so 3.75 rad/s^2 more per step
    EXPECT_EQ(apply_joint_limits(panda, cmd, h, next), 1);
    EXPECT_NEAR(next.qdd(1), std::min(3.75 * k, 7.5), 1e-9) << "step " << k;
    EXPECT_EQ(next.qdd(0), 0.0);
    cmd = next;
  }
}

TEST(JointLimits, WithoutAJerkLimitAVelocityStepIsCutByTheAccelerationLimitAlone)
{
  JointCommand<4> cmd;
  cmd.q << 0.0, 0.5, 0.5, 0.5;
  JointCommand<4> next = cmd;
  next.qd(0) = 1.0;
  EXPECT_EQ(apply_joint_limits(planar, cmd, h, next), 1);
  EXPECT_EQ(next.qd(0), 10.0 * h);
  EXPECT_NEAR(next.qdd(0), 10.0, 1e-9);
}

// Asked for more than qd_max at full acceleration, the joint levels off at qd_max with its
// acceleration ramped out at the jerk limit, instead of being cut to qd_max in one step.
TEST(JointLimits, ApproachesTheVelocityLimitWithinTheJerkLimit)
{
  JointCommand<7> cmd = panda_at_rest();
  cmd.qd(1) = 2.0;
  cmd.qdd(1) = 7.5;  // joint 2: qd_max 2.175, qdd_max 7.5, qddd_max 3750
  for (int k = 0; k < 200; ++k) {
    JointCommand<7> next = cmd;
    next.qd(1) = 3.0;
    apply_joint_limits(panda, cmd, h, next);
    ASSERT_LE(next.qd(1), panda.qd_max[1]) << "step " << k;
    ASSERT_LE(std::abs(next.qdd(1) - cmd.qdd(1)), 3750.0 * h * (1.0 + 1e-9)) << "step " << k;
    cmd = next;
  }
  EXPECT_NEAR(cmd.qd(1), panda.qd_max[1], 1e-6);
  EXPECT_NEAR(cmd.qdd(1), 0.0, 1e-6);
}

// The window the limits leave is applied to qd itself: a step inside it is the IK's qd exactly.
TEST(JointLimits, AStepInsideEveryLimitKeepsTheVelocityOfTheIkBitForBit)
{
  JointCommand<7> cmd = panda_at_rest();
  cmd.qd(3) = 0.3;
  cmd.qdd(3) = 2.0;
  JointCommand<7> next = cmd;
  next.qd(3) = 0.3 + h * 2.0 + 1.234e-4;  // 0.12 rad/s^2 more: a jerk of 123 rad/s^3
  const double wanted = next.qd(3);
  EXPECT_EQ(apply_joint_limits(panda, cmd, h, next), 0);
  EXPECT_EQ(next.qd(3), wanted);
}

// A random moving state for every joint, mid-range: the stop brings each joint to rest with
// zero acceleration, every step within the acceleration and the jerk limit, and then holds.
TEST(ControlledStop, EndsAtRestWithinTheAccelerationAndJerkLimitsFromAnyMovingState)
{
  SplitMix64 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    JointCommand<7> cmd = panda_at_rest();
    for (int i = 0; i < 7; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double scale = trial % 3 == 0 ? 1e-3 : 1.0;  // a third near standstill
      cmd.qd(i) = scale * rng.uniform(-panda.qd_max[j], panda.qd_max[j]);
      cmd.qdd(i) = rng.uniform(-panda.qdd_max[j], panda.qdd_max[j]);
    }
    int steps = 0;
    while (!(cmd.qd.isZero(0.0) && cmd.qdd.isZero(0.0))) {
      const JointCommand<7> next = braking_command(panda, cmd, h);
      for (int i = 0; i < 7; ++i) {
        const auto j = static_cast<std::size_t>(i);
        ASSERT_LE(std::abs(next.qdd(i)), panda.qdd_max[j] * (1.0 + 1e-12)) << "trial " << trial << " joint " << i;
        ASSERT_LE(std::abs(next.qdd(i) - cmd.qdd(i)), panda.qddd_max[j] * h * (1.0 + 1e-9))
            << "trial " << trial << " joint " << i << " step " << steps;
      }
      cmd = next;
      ASSERT_LT(++steps, 400) << "trial " << trial;  // 2.61 / 7.5 s at most, plus the ramps
    }
    const JointCommand<7> held = braking_command(panda, cmd, h);
    EXPECT_EQ(held.q, cmd.q);
    EXPECT_TRUE(held.qd.isZero(0.0));
  }
}

// Begun at the speed the acceleration-only braking bound allows just before a position limit,
// having just accelerated up to it (a state tracking no longer leaves: its bound keeps the room a
// jerk-limited stop needs), a jerk-limited stop would still speed up and overrun the limit: the
// stop brakes harder than the jerk limit, within the acceleration limit, and the joint stays inside.
TEST(ControlledStop, BeforeAPositionLimitBrakesHarderThanTheJerkLimitAndStaysInside)
{
  JointCommand<7> cmd = panda_at_rest();
  const double room = 0.05;
  cmd.q(0) = panda.q_max[0] - room;
  cmd.qd(0) = braking_speed_limit(panda.qdd_max[0], h, room);
  cmd.qdd(0) = panda.qdd_max[0];
  double largest_jerk_step = 0.0;
  for (int k = 0; k < 400; ++k) {
    const JointCommand<7> next = braking_command(panda, cmd, h);
    ASSERT_EQ(next.q(0), cmd.q(0) + h * next.qd(0)) << "the last-resort position clamp acted at step " << k;
    ASSERT_LE(next.q(0), panda.q_max[0]);
    ASSERT_LE(std::abs(next.qdd(0)), panda.qdd_max[0] * (1.0 + 1e-12));
    largest_jerk_step = std::max(largest_jerk_step, std::abs(next.qdd(0) - cmd.qdd(0)));
    cmd = next;
  }
  EXPECT_EQ(cmd.qd(0), 0.0);
  EXPECT_GT(largest_jerk_step, panda.qddd_max[0] * h * 1.5);
}

// The time-optimal stop at jerk J = 7500 within A = 15 (the Panda's joint 1), case by case:
// a trapezoid (v^2 / 2A + v A / 2J from a = 0), a triangle (the deceleration peaks at
// sqrt(J v) < A), a state below the switching curve (releases at once) and one moving away that
// turns back; written out by hand from the phases' polynomials.
TEST(ControlledStop, JerkLimitedStopDistanceFollowsTheTimeOptimalStopCaseByCase)
{
  constexpr double A = 15.0;
  constexpr double J = 7500.0;
  EXPECT_NEAR(jerk_limited_stop_distance(1.0, 0.0, A, J), 1.0 / 30.0 + 1.0 * A / (2.0 * J), 1e-15);
  // The symmetric triangle from a = 0 takes 2 sqrt(v / J) at a mean speed of v / 2.
  EXPECT_NEAR(jerk_limited_stop_distance(0.01, 0.0, A, J), 0.01 * std::sqrt(0.01 / J), 1e-15);
  EXPECT_NEAR(jerk_limited_stop_distance(0.001, -10.0, A, J), 5.1326097006787686e-08, 1e-20);
  EXPECT_NEAR(jerk_limited_stop_distance(-0.001, 10.0, A, J), 9.569538284641384e-06, 1e-18);
  EXPECT_NEAR(jerk_limited_stop_distance(0.5, A, A, J), 0.010375833333333332, 1e-15);
  EXPECT_EQ(jerk_limited_stop_distance(-0.5, -A, A, J), 0.0);  // moving away, not turning
  EXPECT_EQ(jerk_limited_stop_distance(0.0, 0.0, A, J), 0.0);
}

// The bisection of the braking bound: the speed it returns lets the joint stop in time, and one
// a micro-radian per second faster would not.
TEST(JointLimits, TheJerkBrakingSpeedIsTheFastestThatStillStopsInTime)
{
  constexpr double A = 15.0;
  constexpr double J = 7500.0;
  const double margin = jerk_braking_margin(A, J, h);
  const double v = 1.5;
  const double lo = v - h * A;
  const double hi = v + h * A;
  // The room each end of the acceleration window needs; rooms between them cut the window.
  const auto needs = [&](double qd) { return h * qd + jerk_limited_stop_distance(qd, (qd - v) / h, A, J) + margin; };
  for (const double f : {0.1, 0.5, 0.9}) {
    const double room = needs(lo) + f * (needs(hi) - needs(lo));
    ASSERT_FALSE(stops_within(hi, v, room, margin, A, J, h)) << room;
    const double qd = jerk_braking_speed(v, lo, hi, room, margin, A, J, h);
    ASSERT_GT(qd, lo) << room;
    EXPECT_TRUE(stops_within(qd, v, room, margin, A, J, h)) << room;
    EXPECT_FALSE(stops_within(qd + 1e-6, v, room, margin, A, J, h)) << room;
  }
}

// The braking bound's stopping distance (continuous time) bounds how far the discrete
// jerk-limited stop travels, from any speed and acceleration of every Panda joint.
// The bisection both braking bounds share: the last value where the predicate holds, to the
// resolution asked, within a fixed number of halvings wherever the boundary lies.
TEST(JointLimits, TheBisectionFindsTheLastValueWhereAMonotonePredicateHolds)
{
  int calls = 0;
  const auto below = [&calls](double boundary) {
    return [&calls, boundary](double x) {
      ++calls;
      return x <= boundary;
    };
  };
  EXPECT_EQ(largest_where(-1.0, 2.0, 0.0, below(3.0)), 2.0);
  EXPECT_EQ(largest_where(-1.0, 2.0, 0.0, below(-2.0)), -1.0);
  EXPECT_EQ(largest_where(-1.0, 2.0, 0.0, below(-1.0)), -1.0);

  const double found = largest_where(-1.0, 2.0, 0.0, below(0.7));
  EXPECT_LE(found, 0.7);
  EXPECT_GE(found, std::nextafter(0.7, 0.0) - 4.0 * std::numeric_limits<double>::epsilon());

  const double coarse = largest_where(-1.0, 2.0, 1e-6, below(0.7));
  EXPECT_LE(coarse, 0.7);
  EXPECT_GT(coarse, 0.7 - 1e-6);

  // A boundary just above zero: halving down to it would take about a thousand steps.
  calls = 0;
  const double tiny = largest_where(-1.0, 1.0, 0.0, below(1e-300));
  EXPECT_LE(tiny, 1e-300);
  EXPECT_GE(tiny, 0.0);
  EXPECT_LE(calls, 2 + 64);
}

TEST(ControlledStop, TravelsNoFartherThanTheContinuousJerkLimitedStopDistance)
{
  SplitMix64 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    JointCommand<7> cmd = panda_at_rest();
    for (int i = 0; i < 7; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double scale = trial % 3 == 0 ? 1e-2 : 1.0;  // a third near standstill, where the ramps dominate
      cmd.qd(i) = scale * rng.uniform(-panda.qd_max[j], panda.qd_max[j]);
      cmd.qdd(i) = rng.uniform(-panda.qdd_max[j], panda.qdd_max[j]);
    }
    const JointCommand<7> start = cmd;
    Eigen::Matrix<double, 7, 1> q_max = cmd.q;
    Eigen::Matrix<double, 7, 1> q_min = cmd.q;
    for (int k = 0; k < 400 && !at_rest(panda, cmd); ++k) {
      cmd = braking_command(panda, cmd, h);
      q_max = q_max.cwiseMax(cmd.q);
      q_min = q_min.cwiseMin(cmd.q);
    }
    ASSERT_TRUE(at_rest(panda, cmd)) << "trial " << trial;
    for (int i = 0; i < 7; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double A = panda.qdd_max[j];
      const double J = panda.qddd_max[j];
      const double up = jerk_limited_stop_distance(start.qd(i), start.qdd(i), A, J);
      const double down = jerk_limited_stop_distance(-start.qd(i), -start.qdd(i), A, J);
      EXPECT_LE(q_max(i) - start.q(i), up + 1e-12) << "trial " << trial << " joint " << i;
      EXPECT_LE(start.q(i) - q_min(i), down + 1e-12) << "trial " << trial << " joint " << i;
    }
  }
}

// Tracking a speed that drives every joint into its position limit, then stopping at any
// moment: the tracking bound keeps the room a jerk-limited stop needs, so neither the approach
// nor the stop exceeds the jerk or the acceleration limit, and no joint passes its limit.
TEST(ControlledStop, BegunWhileTrackingTowardsAPositionLimitKeepsTheJerkLimitAndStopsInside)
{
  SplitMix64 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const double towards = trial % 2 == 0 ? 1.0 : -1.0;  // the upper limits, then the lower ones
    JointCommand<7> cmd = panda_at_rest();
    for (int i = 0; i < 7; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double room = rng.uniform(0.3, 1.0);
      cmd.q(i) = towards > 0.0 ? panda.q_max[j] - room : panda.q_min[j] + room;
      cmd.qd(i) = rng.uniform(-0.3, 0.3) * panda.qd_max[j];
    }
    const int tracking_steps = static_cast<int>(rng.uniform(0.0, 1500.0));  // the limit is reached within ~0.7 s
    const auto check = [&](const JointCommand<7>& from, const JointCommand<7>& to, const char* phase, int k) {
      for (int i = 0; i < 7; ++i) {
        const auto j = static_cast<std::size_t>(i);
        ASSERT_LE(std::abs(to.qdd(i)), panda.qdd_max[j] * (1.0 + 1e-12)) << phase << " trial " << trial << " step " << k;
        ASSERT_LE(std::abs(to.qdd(i) - from.qdd(i)), panda.qddd_max[j] * h * (1.0 + 1e-9))
            << phase << " trial " << trial << " joint " << i << " step " << k;
        ASSERT_EQ(to.q(i), from.q(i) + h * to.qd(i)) << "the last-resort position clamp acted, " << phase
                                                     << " trial " << trial << " joint " << i << " step " << k;
        ASSERT_LE(to.q(i), panda.q_max[j]);
        ASSERT_GE(to.q(i), panda.q_min[j]);
      }
    };
    for (int k = 0; k < tracking_steps; ++k) {
      JointCommand<7> next;
      for (int i = 0; i < 7; ++i) {
        next.qd(i) = towards * panda.qd_max[static_cast<std::size_t>(i)];
      }
      apply_joint_limits(panda, cmd, h, next);
      check(cmd, next, "tracking", k);
      cmd = next;
    }
    for (int k = 0; k < 600 && !at_rest(panda, cmd); ++k) {
      const JointCommand<7> next = braking_command(panda, cmd, h);
      check(cmd, next, "stop", k);
      cmd = next;
    }
    ASSERT_TRUE(at_rest(panda, cmd)) << "trial " << trial;
  }
}

// A joint commanded from a position just beyond its limit (a start from a reading the monitor
// tolerates) is not pulled back to the limit in one step: it holds, or moves inwards within its
// acceleration and jerk limits; the controlled stop holds it where it is.
TEST(JointLimits, AJointBeyondItsLimitIsNotPulledBackInOneStep)
{
  for (const double outside : {0.01, -0.01}) {
    JointCommand<7> cmd = panda_at_rest();
    cmd.q(0) = outside > 0.0 ? panda.q_max[0] + outside : panda.q_min[0] + outside;
    JointCommand<7> held;
    held.qd.setZero();
    apply_joint_limits(panda, cmd, h, held);
    EXPECT_EQ(held.q(0), cmd.q(0));
    EXPECT_EQ(held.qd(0), 0.0);
    JointCommand<7> further;
    further.qd.setZero();
    further.qd(0) = outside > 0.0 ? 1.0 : -1.0;
    apply_joint_limits(panda, cmd, h, further);
    EXPECT_EQ(further.qd(0), 0.0) << "it may not move further out";
    JointCommand<7> inwards = cmd;
    for (int k = 0; k < 50; ++k) {
      JointCommand<7> next;
      next.qd.setZero();
      next.qd(0) = outside > 0.0 ? -1.0 : 1.0;
      apply_joint_limits(panda, inwards, h, next);
      ASSERT_LE(std::abs(next.qdd(0)), panda.qdd_max[0] * (1.0 + 1e-12)) << "step " << k;
      ASSERT_LE(std::abs(next.qdd(0) - inwards.qdd(0)), panda.qddd_max[0] * h * (1.0 + 1e-9)) << "step " << k;
      inwards = next;
    }
    EXPECT_GT((inwards.q(0) - cmd.q(0)) * (outside > 0.0 ? -1.0 : 1.0), 0.0);
    const JointCommand<7> stopped = braking_command(panda, cmd, h);
    EXPECT_EQ(stopped.q(0), cmd.q(0));
  }
}

// Driven into its limit long enough, a joint comes to rest there, as close as the bound's margin
// allows, and stays: the bound costs no range beyond the margin.
TEST(JointLimits, TrackingIntoAPositionLimitComesToRestAtTheMarginBeforeIt)
{
  JointCommand<7> cmd = panda_at_rest();
  for (int k = 0; k < 3000; ++k) {
    JointCommand<7> next;
    for (int i = 0; i < 7; ++i) {
      next.qd(i) = panda.qd_max[static_cast<std::size_t>(i)];
    }
    apply_joint_limits(panda, cmd, h, next);
    cmd = next;
  }
  for (int i = 0; i < 7; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double margin = jerk_braking_margin(panda.qdd_max[j], panda.qddd_max[j], h);
    EXPECT_LT(std::abs(cmd.qd(i)), 1e-9) << "joint " << i;
    EXPECT_LE(panda.q_max[j] - cmd.q(i), margin + 1e-6) << "joint " << i;
    EXPECT_GE(panda.q_max[j] - cmd.q(i), 0.0) << "joint " << i;
  }
}

// Without a jerk limit the stop is over in the step that reaches zero speed, as it always was;
// with one, once the acceleration is zero too.
TEST(ControlledStop, IsAtRestOnceNoSpeedAndNoAccelerationToRampOutRemain)
{
  JointCommand<4> planar_cmd;
  planar_cmd.q << 0.0, 0.5, 0.5, 0.5;
  planar_cmd.qd(0) = 0.0255;
  int steps = 0;
  while (!at_rest(planar, planar_cmd)) {
    planar_cmd = braking_command(planar, planar_cmd, h);
    ++steps;
  }
  EXPECT_EQ(steps, 3);  // 0.0255 -> 0.0155 -> 0.0055 -> 0
  JointCommand<7> cmd = panda_at_rest();
  cmd.qd(0) = 0.0255;
  const JointCommand<7> next = braking_command(panda, cmd, h);
  EXPECT_FALSE(at_rest(panda, next));
  JointCommand<7> landed = next;
  landed.qd(0) = 0.0;
  EXPECT_FALSE(at_rest(panda, landed)) << "an acceleration is left to ramp out";
  landed.qdd(0) = 0.0;
  EXPECT_TRUE(at_rest(panda, landed));
}

TEST(ControlledStop, WithoutAJerkLimitDeceleratesAtTheAccelerationLimitFromTheFirstStep)
{
  JointCommand<4> cmd;
  cmd.q << 0.0, 0.5, 0.5, 0.5;
  cmd.qd << 1.0, -0.5, 0.005, 0.0;
  const JointCommand<4> next = braking_command(planar, cmd, h);
  EXPECT_EQ(next.qd(0), 1.0 - 10.0 * h);
  EXPECT_EQ(next.qd(1), -0.5 + 10.0 * h);
  EXPECT_EQ(next.qd(2), 0.0);
  EXPECT_EQ(next.qd(3), 0.0);
}

}  // namespace
}  // namespace pkc::firmware
