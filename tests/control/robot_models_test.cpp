// The compile-time robot tables against shared/spec/robots.md.

#include "control/ik/chain_evaluation.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <numbers>

namespace pkc {
namespace {

constexpr double pi = std::numbers::pi;

// Every number of the spec's tables, transcribed here independently of control/models/.
TEST(PandaModel, MatchesTheSpecTable)
{
  constexpr auto m = models::panda();
  const std::array<std::array<double, 3>, 7> dh = {{{0.0, 0.333, 0.0},
                                                    {0.0, 0.0, -pi / 2},
                                                    {0.0, 0.316, pi / 2},
                                                    {0.0825, 0.0, pi / 2},
                                                    {-0.0825, 0.384, -pi / 2},
                                                    {0.0, 0.0, pi / 2},
                                                    {0.088, 0.0, pi / 2}}};
  const std::array<double, 7> q_min = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  const std::array<double, 7> q_max = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  const std::array<double, 7> qd_max = {2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
  const std::array<double, 7> qdd_max = {15, 7.5, 10, 12.5, 15, 20, 20};
  const std::array<double, 7> qddd_max = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
  const std::array<double, 7> q_comfort = {0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4};
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(m.joints[i].a, dh[i][0]) << "frame " << i + 1;
    EXPECT_EQ(m.joints[i].d, dh[i][1]) << "frame " << i + 1;
    EXPECT_EQ(m.joints[i].alpha, dh[i][2]) << "frame " << i + 1;
    EXPECT_EQ(m.joints[i].theta, 0.0) << "frame " << i + 1;
    EXPECT_EQ(m.q_min[i], q_min[i]) << "joint " << i + 1;
    EXPECT_EQ(m.q_max[i], q_max[i]) << "joint " << i + 1;
    EXPECT_EQ(m.qd_max[i], qd_max[i]) << "joint " << i + 1;
    EXPECT_EQ(m.qdd_max[i], qdd_max[i]) << "joint " << i + 1;
    EXPECT_EQ(m.qddd_max[i], qddd_max[i]) << "joint " << i + 1;
    EXPECT_EQ(m.q_comfort[i], q_comfort[i]) << "joint " << i + 1;
  }
  EXPECT_EQ(m.flange.a, 0.0);
  EXPECT_EQ(m.flange.d, 0.107);
  EXPECT_EQ(m.flange.alpha, 0.0);
  EXPECT_EQ(m.flange.theta, 0.0);
  // Capsules between frame origins O_i (O_0 the base, O_F = frame 8, the flange) and their radii.
  const std::array<LinkCapsule, 6> capsules = {{{0, 1, 0.09}, {2, 3, 0.08}, {3, 4, 0.07}, {4, 5, 0.07},
                                                {5, 7, 0.06}, {7, 8, 0.06}}};
  for (std::size_t c = 0; c < 6; ++c) {
    EXPECT_EQ(m.capsules[c].from_frame, capsules[c].from_frame) << "capsule " << c;
    EXPECT_EQ(m.capsules[c].to_frame, capsules[c].to_frame) << "capsule " << c;
    EXPECT_EQ(m.capsules[c].radius, capsules[c].radius) << "capsule " << c;
  }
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
  // Link lengths l = [0.40, 0.35, 0.30, 0.25] as the a of the next frame (the last one the flange's).
  const std::array<double, 4> next_a = {m.joints[1].a, m.joints[2].a, m.joints[3].a, m.flange.a};
  const std::array<double, 4> lengths = {0.40, 0.35, 0.30, 0.25};
  const std::array<double, 4> q_comfort = {0.0, 0.5, 0.5, 0.5};
  EXPECT_EQ(m.joints[0].a, 0.0) << "joint 1 at the base";
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(next_a[i], lengths[i]) << "link " << i + 1;
    EXPECT_EQ(m.joints[i].d, 0.0);
    EXPECT_EQ(m.joints[i].alpha, 0.0) << "parallel z axes: a planar chain";
    EXPECT_EQ(m.joints[i].theta, 0.0);
    EXPECT_EQ(m.q_min[i], -2.967) << "joint " << i + 1;
    EXPECT_EQ(m.q_max[i], 2.967) << "joint " << i + 1;
    EXPECT_EQ(m.qd_max[i], 2.0) << "joint " << i + 1;
    EXPECT_EQ(m.qdd_max[i], 10.0) << "joint " << i + 1;
    EXPECT_EQ(m.qddd_max[i], std::numeric_limits<double>::infinity()) << "the spec gives no jerk limit";
    EXPECT_EQ(m.q_comfort[i], q_comfort[i]) << "joint " << i + 1;
    // One capsule per link, between consecutive joint points (frames i + 1 and i + 2).
    EXPECT_EQ(m.capsules[i].from_frame, static_cast<int>(i) + 1);
    EXPECT_EQ(m.capsules[i].to_frame, static_cast<int>(i) + 2);
    EXPECT_EQ(m.capsules[i].radius, 0.04);
  }
  EXPECT_EQ(m.flange.d, 0.0);
  EXPECT_EQ(m.flange.alpha, 0.0);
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
