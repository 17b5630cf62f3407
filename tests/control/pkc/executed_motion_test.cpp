// The executed-motion score of benchmarks.md: l integrated with the trapezoidal rule at h_RT, each
// sample's l taken with that sample's own control; forward Euler of the IK on both levels.

#include "control/ik/differential_ik.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/executed_motion.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "control/trajectory/straight_line.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace pkc {
namespace {

constexpr auto planar = models::planar4();
using Objective = WeightedObjective<4, 2, 4>;
using Motion = ExecutedMotion<models::Planar4, IkLevel::velocity, Objective>;

Eigen::Vector4d start() { return {0.3, -0.4, 0.5, 0.2}; }

// u(t) = a + b t held for each 1 ms step, the task held where it starts.
Motion run_linear_control(const Objective& objective, const Eigen::Vector4d& a, const Eigen::Vector4d& b, int steps)
{
  Motion motion(planar, objective, PkcSettings{}, start(), 1e-3);
  TaskReference<2> hold;
  hold.pose = motion.evaluation().pose;
  for (int i = 0; i < steps; ++i) {
    EXPECT_TRUE(motion.step(hold, a + 1e-3 * i * b));
  }
  return motion;
}

TEST(ExecutedMotion, IntegratesTheControlPenaltyOfEachSampleWithItsOwnControl)
{
  // l = l_u = |u|^2 / 2 with u linear in t: the integral over [0, 1 s] is closed form. A score
  // that paired each state with the previous step's control is 1.2e-3 low here, over a hundred
  // times the tolerance.
  const Objective control_only{{0.0, 0.0, 1.0, 0.0, 0.3}};
  const Eigen::Vector4d a(0.2, -0.1, 0.4, 0.3);
  const Eigen::Vector4d b(1.0, 0.5, -0.8, 0.6);
  const Motion motion = run_linear_control(control_only, a, b, 1000);
  const double exact = 0.5 * (a.squaredNorm() + a.dot(b) + b.squaredNorm() / 3.0);
  EXPECT_NEAR(motion.time(), 1.0, 1e-12);
  EXPECT_NEAR(motion.cost(), exact, 1e-5);
}

TEST(ExecutedMotion, ScoresNothingBeforeTheFirstStep)
{
  const Objective comfort{{0.0, 2.0, 1.0, 0.0, 0.3}};
  const Motion motion(planar, comfort, PkcSettings{}, start(), 1e-3);
  EXPECT_EQ(motion.cost(), 0.0);
  EXPECT_GT(motion.stage_cost(), 0.0);
}

TEST(ExecutedMotion, RmrcHoldingItsPoseScoresTheComfortCostOverTheDuration)
{
  // u = 0 and a task reference at the start pose: q stays at q0, so L = T l_Cmf(q0).
  const Objective comfort{{0.0, 1.0, 0.0, 0.0, 0.3}};
  const Motion motion = run_linear_control(comfort, Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero(), 500);
  const Eigen::Vector4d q_cmf(planar.q_comfort.data());
  const double l0 = 0.5 * (start() - q_cmf).squaredNorm();
  EXPECT_LT((motion.q() - start()).norm(), 1e-12);
  EXPECT_NEAR(motion.cost(), 0.5 * l0, 1e-12);
}

TEST(ExecutedMotion, AMotionThatCannotBeEvaluatedHasNoScore)
{
  // Stretched out, the planar arm's J J^T is singular: the IK cannot be stepped from there.
  const Objective comfort{{0.0, 1.0, 1.0, 0.0, 0.3}};
  Motion motion(planar, comfort, PkcSettings{}, Eigen::Vector4d::Zero(), 1e-3);
  TaskReference<2> hold;
  hold.pose.position = Eigen::Vector3d(1.3, 0.0, 0.0);
  EXPECT_FALSE(motion.step(hold, Eigen::Vector4d::Zero()));
  EXPECT_TRUE(std::isnan(motion.cost()));
  EXPECT_FALSE(motion.step(hold, Eigen::Vector4d::Zero()));
}

// Acceleration level: the state carries qd, and each step is forward Euler of seed eq. (2),
// qdd = J# (wdd + Kd (wd_dot - J qd) + Kp e - Jdot qd) + N (u - k qd).
using AccelerationMotion = ExecutedMotion<models::Planar4, IkLevel::acceleration, Objective>;

TEST(ExecutedMotion, OnAccelerationLevelRmrcWithTheTaskHeldStaysAtRest)
{
  // A zero-length line from the start pose and u = 0: no task error, no reference motion, no
  // nullspace drive, so qdd = 0 exactly and L = T l_Cmf(q0).
  const Objective comfort{{0.0, 1.0, 0.0, 0.0, 0.3}};
  AccelerationMotion motion(planar, comfort, PkcSettings{}, start(), 1e-3);
  const StraightLineTrajectory<2> still(motion.evaluation().pose, motion.evaluation().pose.position, 1.0);
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(motion.step(still.at(motion.time()), Eigen::Vector4d::Zero()));
  }
  EXPECT_EQ(motion.q(), start());
  EXPECT_EQ(motion.qd(), Eigen::Vector4d::Zero());
  EXPECT_EQ(motion.qdd(), Eigen::Vector4d::Zero());
  const Eigen::Vector4d q_cmf(planar.q_comfort.data());
  EXPECT_NEAR(motion.cost(), 0.5 * 0.5 * (start() - q_cmf).squaredNorm(), 1e-12);
}

TEST(ExecutedMotion, OnAccelerationLevelAConstantNullspaceControlDrivesQdToNuOverKAtTheDiscreteRate)
{
  // From rest with the task held, qd stays in the nullspace of J(q0) (to first order in the
  // motion) and obeys qd_{n+1} = (1 - h k) qd_n + h N u, so qd_n = (1 - (1 - h k)^n) N u / k, and forward Euler
  // gives q_n = q0 + h sum_{m<n} qd_m. The closed form takes N at q0: the arm moves 1.2e-5 rad in
  // the 0.2 s, which changes N, and so qd, by about that relative amount (measured 1.8e-5 on qd,
  // 8.7e-6 on q - q0). The tolerance 1e-4 is five times that and far below what another
  // integrator gives: the continuous law, 1 - exp(-k t), differs by 1.6e-3 at the end, a
  // position update with the new qd (semi-implicit) by 8e-3 of the displacement. k = 8, not the
  // default 5, so that no other gain of the same value passes for it.
  PkcSettings settings;
  settings.gains.k_null = 8.0;
  const double h = 1e-3;
  const double k = settings.gains.k_null;
  const Objective comfort{{0.0, 1.0, 1.0, 0.0, 0.3}};
  AccelerationMotion motion(planar, comfort, settings, start(), h);
  TaskReference<2> hold;
  hold.pose = motion.evaluation().pose;
  const Eigen::Vector4d u(1e-3, -5e-4, 8e-4, 3e-4);
  const Eigen::Vector4d v_limit = motion.evaluation().pinv.nullspace * u / k;
  ASSERT_GT(v_limit.norm(), 0.5 * u.norm() / k);  // u is mostly in the nullspace
  double decay = 1.0;    // (1 - h k)^n
  double qd_sum = 0.0;   // sum_{m<n} (1 - (1 - h k)^m), in units of N u / k
  for (int n = 1; n <= 200; ++n) {
    qd_sum += 1.0 - decay;
    decay *= 1.0 - h * k;
    ASSERT_TRUE(motion.step(hold, u));
    const Eigen::Vector4d qd_expected = (1.0 - decay) * v_limit;
    const Eigen::Vector4d dq_expected = h * qd_sum * v_limit;
    EXPECT_LT((motion.qd() - qd_expected).norm(), 1e-4 * qd_expected.norm()) << "step " << n;
    if (n > 1) {
      EXPECT_LT((motion.q() - start() - dq_expected).norm(), 1e-4 * dq_expected.norm()) << "step " << n;
    }
  }
}

TEST(ExecutedMotion, OnAccelerationLevelEveryStepIsForwardEulerOfSeedEquation2)
{
  // A moving task and a large control, so that Jdot qd and the damping of qd are not negligible:
  // q_{n+1} = q_n + h qd_n, qd_{n+1} = qd_n + h qdd(q_n, qd_n, u), qdd from the IK at the
  // step's state with first-order derivatives (Jdot).
  const Objective comfort{{0.0, 1.0, 1.0, 0.0, 0.3}};
  const double h = 1e-3;
  AccelerationMotion motion(planar, comfort, PkcSettings{}, start(), h);
  const StraightLineTrajectory<2> line(motion.evaluation().pose, Eigen::Vector3d(0.5, 0.6, 0.0), 0.5);
  const Eigen::Vector4d u(2.0, -1.0, 1.5, 0.5);
  ChainEvaluation<4, 2> e;
  double max_jdot_qd = 0.0;
  for (int n = 0; n < 400; ++n) {
    const Eigen::Vector4d q = motion.q();
    const Eigen::Vector4d qd = motion.qd();
    const TaskReference<2> ref = line.at(motion.time());
    ASSERT_NE(evaluate_chain(planar, q, PseudoInverseSettings{}, Derivatives::first_order, e),
              PseudoInverseStatus::singular);
    const Eigen::Vector4d qdd = acceleration_ik(e, qd, ref, u, IkGains{});
    Eigen::Matrix<double, 2, 4> J_dot;
    jacobian_time_derivative(e.dJ, qd, J_dot);
    max_jdot_qd = std::max(max_jdot_qd, (J_dot * qd).norm());
    ASSERT_TRUE(motion.step(ref, u));
    EXPECT_LT((motion.qdd() - qdd).norm(), 1e-12 * std::max(1.0, qdd.norm())) << "step " << n;
    EXPECT_LT((motion.q() - (q + h * qd)).norm(), 1e-14) << "step " << n;
    EXPECT_LT((motion.qd() - (qd + h * qdd)).norm(), 1e-14) << "step " << n;
  }
  EXPECT_GT(max_jdot_qd, 1e-2);  // the Jdot term took part
}

}  // namespace
}  // namespace pkc
