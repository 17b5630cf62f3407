// Behaviour of the pseudo-inverse, the nullspace projector and the differential IK.

#include "control/ik/differential_ik.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/trajectory/straight_line.hpp"
#include "tests/control/random_configuration.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace pkc {
namespace {

using Vec7 = Eigen::Matrix<double, 7, 1>;
using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr auto panda = models::panda();

ChainEvaluation<7, 6> evaluate(const Vec7& q, const PseudoInverseSettings& s = {})
{
  ChainEvaluation<7, 6> e;
  evaluate_chain(panda, q, s, Derivatives::first_order, e);
  return e;
}

TEST(PseudoInverse, IsARightInverseAwayFromSingularities)
{
  SplitMix64 rng(7);
  for (int s = 0; s < 50; ++s) {
    const auto e = evaluate(test::random_configuration(panda, rng, 0.01));
    EXPECT_EQ(e.pinv.status, PseudoInverseStatus::ok);
    EXPECT_LT((e.J * e.pinv.J_pinv - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 1e-10);
  }
}

TEST(NullspaceProjector, IsSymmetricIdempotentAndAnnihilatedByJ)
{
  SplitMix64 rng(8);
  for (int s = 0; s < 50; ++s) {
    const auto e = evaluate(test::random_configuration(panda, rng, 0.01));
    const Mat7& N = e.pinv.nullspace;
    EXPECT_LT((N * N - N).norm(), 1e-10);
    EXPECT_LT((N - N.transpose()).norm(), 1e-10);
    EXPECT_LT((e.J * N).norm(), 1e-10);
    // Rank 1 for the Panda: trace of a projector is its rank.
    EXPECT_NEAR(N.trace(), 1.0, 1e-10);
  }
}

TEST(PseudoInverse, ReportsSingularityAtTheStretchedPose)
{
  // q = 0 aligns joints 1, 3, 5, 7: J J^T is singular, so the exact inverse does not exist.
  const auto e = evaluate(Vec7::Zero());
  EXPECT_EQ(e.pinv.status, PseudoInverseStatus::singular);
  EXPECT_LT(e.pinv.manipulability, 1e-6);
}

TEST(PseudoInverse, DampingBoundsJointSpeedsNearSingularity)
{
  const PseudoInverseSettings damped{0.02, 1e-3};
  const auto e = evaluate(Vec7::Zero(), damped);
  EXPECT_EQ(e.pinv.status, PseudoInverseStatus::damped);
  EXPECT_NEAR(e.pinv.damping_sq, 1e-3, 1e-9);
  // |J#| <= 1 / (2 lambda) for a damped least-squares inverse.
  EXPECT_LE(e.pinv.J_pinv.operatorNorm(), 1.0 / (2.0 * std::sqrt(1e-3)) + 1e-9);
  // Away from the threshold the damped inverse is the exact one.
  const auto comfort = evaluate(Vec7(panda.q_comfort.data()), damped);
  EXPECT_EQ(comfort.pinv.status, PseudoInverseStatus::ok);
  EXPECT_DOUBLE_EQ(comfort.pinv.damping_sq, 0.0);
}

// Where the damping sets in, J#, N and their derivatives are continuous: the schedule
// lambda^2 = lambda_max^2 (1 - m / m_t)^2 has no kink at m = m_t for the optimiser to meet. (With
// lambda_max^2 (1 - (m / m_t)^2) the derivative of J# r jumped there by 1.98 on this path.)
TEST(PseudoInverse, TheDampingSetsInWithoutAJumpInTheDerivatives)
{
  const PseudoInverseSettings damped{0.02, 1e-3};
  const Vec7 q_cmf(panda.q_comfort.data());
  Vec7 bent = Vec7::Zero();
  bent(3) = -0.0698;
  const auto q_at = [&](double a) { return Vec7((1.0 - a) * q_cmf + a * bent); };
  double ok = 0.0;  // m above the threshold
  double low = 1.0;
  ASSERT_EQ(evaluate(q_at(low), damped).pinv.status, PseudoInverseStatus::damped);
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (ok + low);
    (evaluate(q_at(mid), damped).pinv.status == PseudoInverseStatus::ok ? ok : low) = mid;
  }
  Vec6 r = Vec6::Zero();
  r.head<3>().setConstant(0.1);
  const auto d_action_at = [&](double a) {
    const auto e = evaluate(q_at(a), damped);
    Mat7 d;
    pseudo_inverse_action_derivative(e.J, e.dJ, e.pinv, r, Vec7::Zero().eval(), d);
    return d;
  };
  const auto above = evaluate(q_at(ok - 1e-9), damped);
  const auto below = evaluate(q_at(low + 1e-9), damped);
  ASSERT_EQ(above.pinv.status, PseudoInverseStatus::ok);
  ASSERT_EQ(below.pinv.status, PseudoInverseStatus::damped);
  EXPECT_LT((below.pinv.J_pinv - above.pinv.J_pinv).norm(), 1e-6);
  EXPECT_LT((d_action_at(low + 1e-9) - d_action_at(ok - 1e-9)).norm(), 1e-3);
}

// A singular evaluation leaves no finite J# or N behind from the configuration before it.
TEST(PseudoInverse, ASingularEvaluationLeavesNoStaleInverse)
{
  ChainEvaluation<7, 6> e;
  ASSERT_EQ(evaluate_chain(panda, Vec7(panda.q_comfort.data()), PseudoInverseSettings{}, Derivatives::none, e),
            PseudoInverseStatus::ok);
  ASSERT_EQ(evaluate_chain(panda, Vec7::Zero().eval(), PseudoInverseSettings{}, Derivatives::none, e),
            PseudoInverseStatus::singular);
  EXPECT_FALSE(e.pinv.J_pinv.allFinite());
  EXPECT_FALSE(e.pinv.nullspace.allFinite());
}

TEST(VelocityIk, ProducesTheEffectiveTaskVelocityWhateverTheNullspaceControl)
{
  SplitMix64 rng(9);
  const IkGains gains;
  for (int s = 0; s < 20; ++s) {
    const Vec7 q = test::random_configuration(panda, rng, 0.01);
    const auto e = evaluate(q);
    TaskReference<6> ref;
    ref.pose = evaluate(q + test::random_vector<7>(rng, 0.02)).pose;
    ref.velocity = test::random_vector<6>(rng, 0.2);
    const Vec6 w_eff = effective_task_velocity(e, ref, gains);
    const Vec7 qd_rmrc = velocity_ik(e, ref, Vec7::Zero(), gains);
    const Vec7 qd_asc = velocity_ik(e, ref, test::random_vector<7>(rng, 2.0), gains);
    EXPECT_LT((e.J * qd_rmrc - w_eff).norm(), 1e-10);
    EXPECT_LT((e.J * qd_asc - w_eff).norm(), 1e-10);
    // RMRC is the minimum-norm solution: any nullspace motion only adds speed.
    EXPECT_LE(qd_rmrc.norm(), qd_asc.norm() + 1e-12);
  }
}

TEST(AccelerationIk, ProducesTheEffectiveTaskAcceleration)
{
  SplitMix64 rng(10);
  const IkGains gains;
  for (int s = 0; s < 20; ++s) {
    const Vec7 q = test::random_configuration(panda, rng, 0.01);
    const Vec7 qd = test::random_vector<7>(rng, 1.0);
    const auto e = evaluate(q);
    TaskReference<6> ref;
    ref.pose = e.pose;
    ref.velocity = e.J * qd;
    ref.acceleration = test::random_vector<6>(rng, 1.0);
    const Vec7 qdd = acceleration_ik(e, qd, ref, test::random_vector<7>(rng, 2.0), gains);
    Eigen::Matrix<double, 6, 7> J_dot;
    jacobian_time_derivative(e.dJ, qd, J_dot);
    // On the reference (zero error): J qdd + Jdot qd = wd_ddot.
    EXPECT_LT((e.J * qdd + J_dot * qd - ref.acceleration).norm(), 1e-9);
  }
}

TEST(AccelerationIk, NullspaceDampingDecaysSelfMotion)
{
  // With the task on its reference and u = 0, the nullspace part of qdd is -k qd for a pure
  // self-motion qd (N J# = 0 and N qd = qd); the range part only bends the path (Jdot qd).
  const Vec7 q(panda.q_comfort.data());
  const auto e = evaluate(q);
  const Vec7 qd = e.pinv.nullspace * Vec7::Ones();
  TaskReference<6> ref;
  ref.pose = e.pose;
  const IkGains gains;
  const Vec7 qdd = acceleration_ik(e, qd, ref, Vec7::Zero(), gains);
  EXPECT_LT((e.pinv.nullspace * qdd + gains.k_null * qd).norm(), 1e-9);
}

// scenarios.md, panda-manipulability under RMRC (K = 5, forward Euler at 1 ms): the reference
// figures m0 = 0.0802, minimum 0.0183 (22.8 %) at t = 3.97 s, minimum joint-limit margin 0.373 rad
// on joint 4, peak joint speed 1.94 rad/s.
TEST(Rmrc, ReproducesThePandaManipulabilityScenarioReference)
{
  Vec7 q(panda.q_comfort.data());
  ChainEvaluation<7, 6> e;
  evaluate_chain(panda, q, {}, Derivatives::none, e);
  const StraightLineTrajectory<6> line(e.pose, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0);
  const IkGains gains;
  const double h = 1e-3;
  double m_min = e.pinv.manipulability;
  double t_min = 0.0;
  double margin_min = 1e9;
  int margin_joint = -1;
  double qd_peak = 0.0;
  const double m0 = e.pinv.manipulability;
  double max_tracking_error = 0.0;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * h;
    evaluate_chain(panda, q, {}, Derivatives::none, e);
    const auto ref = line.at(t);
    max_tracking_error = std::max(max_tracking_error, task_error<6>(ref.pose, e.pose).norm());
    if (e.pinv.manipulability < m_min) {
      m_min = e.pinv.manipulability;
      t_min = t;
    }
    for (int i = 0; i < 7; ++i) {
      const auto idx = static_cast<std::size_t>(i);
      const double margin = std::min(q(i) - panda.q_min[idx], panda.q_max[idx] - q(i));
      if (margin < margin_min) {
        margin_min = margin;
        margin_joint = i;
      }
    }
    const Vec7 qd = velocity_ik(e, ref, Vec7::Zero(), gains);
    qd_peak = std::max(qd_peak, qd.cwiseAbs().maxCoeff());
    q += h * qd;
  }
  EXPECT_NEAR(m0, 0.0802, 5e-5);
  EXPECT_NEAR(m_min, 0.0183, 1e-4);
  EXPECT_NEAR(m_min / m0, 0.228, 1e-3);
  EXPECT_NEAR(t_min, 3.97, 0.02);
  EXPECT_NEAR(margin_min, 0.373, 1e-3);
  EXPECT_EQ(margin_joint, 3);
  EXPECT_NEAR(qd_peak, 1.94, 0.01);
  EXPECT_LT(max_tracking_error, 1e-3);
}

}  // namespace
}  // namespace pkc
