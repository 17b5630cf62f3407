// The compile-time robot tables against shared/spec/robots.md.

#include "control/ik/chain_evaluation.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>

namespace pkc {
namespace {

constexpr double pi = std::numbers::pi;

TEST(PandaModel, MatchesTheSpecTable)
{
  constexpr auto m = models::panda();
  EXPECT_DOUBLE_EQ(m.joints[0].d, 0.333);
  EXPECT_DOUBLE_EQ(m.joints[1].alpha, -pi / 2);
  EXPECT_DOUBLE_EQ(m.joints[2].d, 0.316);
  EXPECT_DOUBLE_EQ(m.joints[3].a, 0.0825);
  EXPECT_DOUBLE_EQ(m.joints[4].a, -0.0825);
  EXPECT_DOUBLE_EQ(m.joints[4].d, 0.384);
  EXPECT_DOUBLE_EQ(m.joints[6].a, 0.088);
  EXPECT_DOUBLE_EQ(m.flange.d, 0.107);
  EXPECT_DOUBLE_EQ(m.q_max[3], -0.0698);
  EXPECT_DOUBLE_EQ(m.q_min[5], -0.0175);
  EXPECT_DOUBLE_EQ(m.q_max[5], 3.7525);
  EXPECT_DOUBLE_EQ(m.qd_max[4], 2.61);
  EXPECT_DOUBLE_EQ(m.qdd_max[1], 7.5);
  EXPECT_DOUBLE_EQ(m.qddd_max[0], 7500.0);
  EXPECT_DOUBLE_EQ(m.qddd_max[1], 3750.0);
  EXPECT_DOUBLE_EQ(m.qddd_max[6], 10000.0);
  EXPECT_DOUBLE_EQ(m.q_comfort[3], -3 * pi / 4);
  EXPECT_EQ(m.capsules[4].from_frame, 5);
  EXPECT_EQ(m.capsules[4].to_frame, 7);
  EXPECT_EQ(m.capsules[5].to_frame, 8);
  EXPECT_DOUBLE_EQ(m.capsules[0].radius, 0.09);
}

TEST(PandaModel, LimitsAreAsymmetricForJointsFourAndSix)
{
  constexpr auto m = models::panda();
  EXPECT_NE(m.q_min[3], -m.q_max[3]);
  EXPECT_NE(m.q_min[5], -m.q_max[5]);
  for (int i = 0; i < 7; ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_LT(m.q_min[k], m.q_comfort[k]);
    EXPECT_GT(m.q_max[k], m.q_comfort[k]);
  }
}

TEST(PandaModel, FlangeAtComfortPoseMatchesCheckValue)
{
  constexpr auto m = models::panda();
  ChainEvaluation<7, 6> eval;
  evaluate_chain(m, Eigen::Matrix<double, 7, 1>(m.q_comfort.data()), PseudoInverseSettings{},
                 Derivatives::none, eval);
  // Spec check value (0.307, 0.000, 0.590) and scenario value (0.3069, 0.0000, 0.5903): 4 digits given.
  EXPECT_NEAR(eval.pose.position.x(), 0.3069, 5e-5);
  EXPECT_NEAR(eval.pose.position.y(), 0.0, 5e-5);
  EXPECT_NEAR(eval.pose.position.z(), 0.5903, 5e-5);
  // Manipulability at the start of panda-manipulability (scenarios.md: m0 = 0.0802).
  EXPECT_NEAR(eval.pinv.manipulability, 0.0802, 5e-5);
}

TEST(PandaModel, ZeroConfigurationStacksTheLinksAlongZ)
{
  FrameKinematics<7> frames;
  forward_kinematics(models::panda(), Eigen::Matrix<double, 7, 1>(Eigen::Matrix<double, 7, 1>::Zero()), frames);
  // At q = 0: x = 0.0825 - 0.0825 + 0.088, z = 0.333 + 0.316 + 0.384 - 0.107 (flange points down).
  EXPECT_NEAR(frames.origin[8].x(), 0.088, 1e-12);
  EXPECT_NEAR(frames.origin[8].y(), 0.0, 1e-12);
  EXPECT_NEAR(frames.origin[8].z(), 0.333 + 0.316 + 0.384 - 0.107, 1e-12);
}

TEST(Planar4Model, MatchesTheSpecTable)
{
  constexpr auto m = models::planar4();
  EXPECT_DOUBLE_EQ(m.joints[1].a + m.joints[2].a + m.joints[3].a + m.flange.a, 1.30);
  EXPECT_DOUBLE_EQ(m.q_max[2], 2.967);
  EXPECT_DOUBLE_EQ(m.qd_max[0], 2.0);
  EXPECT_DOUBLE_EQ(m.qdd_max[3], 10.0);
  EXPECT_EQ(m.qddd_max[3], std::numeric_limits<double>::infinity());  // the spec gives no jerk limit
  EXPECT_DOUBLE_EQ(m.q_comfort[1], 0.5);
  EXPECT_DOUBLE_EQ(m.capsules[3].radius, 0.04);
}

TEST(Planar4Model, ScenarioStartMatchesSpecEndEffector)
{
  FrameKinematics<4> frames;
  forward_kinematics(models::planar4(), Eigen::Vector4d(1.0, -0.6, -0.6, -0.6), frames);
  // scenarios.md planar4-obstacle: end effector at (1.0067, 0.2339).
  EXPECT_NEAR(frames.origin[5].x(), 1.0067, 5e-5);
  EXPECT_NEAR(frames.origin[5].y(), 0.2339, 5e-5);
  EXPECT_DOUBLE_EQ(frames.origin[5].z(), 0.0);
  // Joint points: link 1 ends at l1 (cos q1, sin q1).
  EXPECT_NEAR(frames.origin[2].x(), 0.40 * std::cos(1.0), 1e-15);
  EXPECT_NEAR(frames.origin[2].y(), 0.40 * std::sin(1.0), 1e-15);
}

}  // namespace
}  // namespace pkc
