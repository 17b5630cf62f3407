// The servo on the panda-manipulability scenario: RMRC reproduces the scenario's reference
// figures, ASC and the ASC planner improve on it, the limits hold, and the acceleration level
// tracks the task.

#include "tests/firmware/panda_rig.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace pkc::firmware {
namespace {

struct Figures {
  double m0 = 0.0;
  double m_min = 1e9;
  double max_position_error = 0.0;
};

Figures run_scenario(const test::RigOptions& options, int frames = 6'000)
{
  auto rig = std::make_unique<test::PandaRig<>>(options);
  EXPECT_TRUE(rig->started);
  Figures f;
  for (int k = 0; k < frames; ++k) {
    rig->executive.run_frames(1);
    if (k == 0) {
      f.m0 = rig->servo.manipulability();
    }
    f.m_min = std::min(f.m_min, rig->servo.manipulability());
    f.max_position_error = std::max(f.max_position_error, rig->servo.task_position_error());
  }
  EXPECT_EQ(rig->servo.stop_reason(), StopReason::none);
  return f;
}

test::RigOptions rmrc()
{
  test::RigOptions o;
  o.with_mpc = false;
  o.servo_fallback = AscLaw{};  // gain 0: u = 0
  return o;
}

// shared/spec/scenarios.md: m0 = 0.0802, RMRC minimum 22.8 % of m0. Our run is the spec's
// simulation (K = 5 1/s, forward Euler at 1 ms); 0.5 % points cover the rounding of the
// published figures.
TEST(PandaManipulability, RmrcReproducesTheScenarioReferenceFigures)
{
  const Figures f = run_scenario(rmrc());
  EXPECT_NEAR(f.m0, 0.0802, 5e-5);
  EXPECT_NEAR(f.m_min / f.m0, 0.228, 0.005);
  EXPECT_LT(f.max_position_error, 1e-3);
}

// Spec: ASC with k = 50 reaches 40.9 % of m0 (the servo computes the law every tick).
TEST(PandaManipulability, ServoSideAscReproducesTheScenarioReferenceFigure)
{
  test::RigOptions o = rmrc();
  o.servo_fallback = manipulability_asc(50.0);
  const Figures f = run_scenario(o);
  EXPECT_NEAR(f.m_min / f.m0, 0.409, 0.005);
}

// The planned ASC (nodes every 100 ms, interpolated) lies between RMRC and no worse than a few
// points below the per-tick law it samples.
TEST(PandaManipulability, AscPlannerThroughTheMpcRaisesTheMinimumWellAboveRmrc)
{
  const Figures planned = run_scenario(test::RigOptions{});
  EXPECT_GT(planned.m_min / planned.m0, 0.228 + 0.10);
  EXPECT_LT(planned.max_position_error, 2e-3);
}

// Every ASC plan continues the control in force where it starts (the continuity constraint), bit
// for bit: its node 0 is the previous plan at its start.
TEST(PandaManipulability, EveryAscPlanStartsWithTheControlInForce)
{
  auto rig = std::make_unique<test::PandaRig<>>(test::RigOptions{});
  panda::Plan previous{};
  std::uint32_t seen = 0;
  int checked = 0;
  for (int k = 0; k < 1'000; ++k) {
    rig->executive.run_frames(1);
    if (rig->mpc.plans_published() != seen) {
      seen = rig->mpc.plans_published();
      const panda::Plan& plan = rig->mpc.last_published();
      if (previous.node_count > 0) {
        EXPECT_EQ(plan.u[0], interpolate(previous, plan.start_ns)) << "plan " << plan.sequence;
        ++checked;
      }
      previous = plan;
    }
  }
  EXPECT_EQ(checked, 9);
}

// Eq. (2) with Kp = 25, Kd = 10 and the exact feed-forward: the error stays at the Euler
// discretisation's level (measured 0.09 mm) while no joint limit is active. RMRC on this level
// is not used here: its undamped approach to the singularity saturates the velocity limits.
TEST(PandaManipulability, AccelerationLevelWithAscTracksTheTaskWithinAQuarterMillimetre)
{
  test::RigOptions o = rmrc();
  o.level = IkLevel::acceleration;
  o.servo_fallback = manipulability_asc(50.0);
  auto rig = std::make_unique<test::PandaRig<>>(o);
  double max_error = 0.0;
  for (int k = 0; k < 6'000; ++k) {
    rig->executive.run_frames(1);
    max_error = std::max(max_error, rig->servo.task_position_error());
  }
  EXPECT_EQ(rig->servo.limited_joint_ticks(), 0U);
  EXPECT_LT(max_error, 2.5e-4);
}

// A nullspace control that pushes away from the comfort pose with a huge gain (u = 200 (q - q_cmf))
// drives joints into their limits: every target
// stays inside the position limits, inside the velocity limits, and changes its velocity by at
// most qdd_max h per tick.
TEST(Servo, TargetsRespectPositionVelocityAndAccelerationLimitsUnderAHugeNullspaceControl)
{
  test::RigOptions o = rmrc();
  o.servo_fallback.gain = -200.0;
  o.servo_fallback.weights.comfort = 1.0;
  auto rig = std::make_unique<test::PandaRig<>>(o);
  const models::Panda& model = test::panda_model();
  auto previous = rig->arm.last_targets();
  for (int k = 0; k < 6'000; ++k) {
    rig->executive.run_frames(1);
    const auto& now = rig->arm.last_targets();
    for (std::size_t i = 0; i < 7; ++i) {
      ASSERT_LE(now[i].position, model.q_max[i]) << "tick " << k << " joint " << i;
      ASSERT_GE(now[i].position, model.q_min[i]) << "tick " << k << " joint " << i;
      ASSERT_LE(std::abs(now[i].velocity), model.qd_max[i] + 1e-12);
      ASSERT_LE(std::abs(now[i].velocity - previous[i].velocity), model.qdd_max[i] * 1e-3 * (1 + 1e-9) + 1e-12)
          << "tick " << k << " joint " << i;
    }
    previous = now;
  }
  EXPECT_GT(rig->servo.limited_joint_ticks(), 0U);
}

}  // namespace
}  // namespace pkc::firmware
