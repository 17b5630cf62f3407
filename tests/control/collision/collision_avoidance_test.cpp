// l_CA (seed eq. 26) and its analytic gradient, for the Panda and planar4.

#include "control/objectives/collision_avoidance.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/gradient_check.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <random>
#include <type_traits>

namespace pkc {
namespace {

using collision::Capsule;
using collision::CollisionWorld;
using collision::Obstacle;
using collision::RoundedBox;
using collision::Sphere;

template <int N, int M, int C>
Eigen::Matrix<double, N, 1> random_configuration(const RobotModel<N, M, C>& model, std::mt19937_64& rng)
{
  Eigen::Matrix<double, N, 1> q;
  for (int i = 0; i < N; ++i) {
    const auto k = static_cast<std::size_t>(i);
    q(i) = std::uniform_real_distribution<double>(model.q_min[k], model.q_max[k])(rng);
  }
  return q;
}

template <int N, int M, int C, int K, int S>
double cost_at(const RobotModel<N, M, C>& model, const Eigen::Matrix<double, N, 1>& q, const CollisionWorld<K, S>& world,
               double time, const CollisionAvoidanceSettings& settings,
               std::type_identity_t<Eigen::Matrix<double, N, 1>>* gradient)
{
  FrameKinematics<N> frames;
  forward_kinematics(model, q, frames);
  return collision_avoidance_cost(model, frames, world, time, settings, gradient);
}

Eigen::Vector3d random_offset(std::mt19937_64& rng, double lo, double hi)
{
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d u = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  return std::uniform_real_distribution<double>(lo, hi)(rng) * u;
}

// Obstacles of every shape near the links of the arm at q, so that several pairs are active.
template <int N, int M, int C>
CollisionWorld<4, 8> obstacles_near_links(const RobotModel<N, M, C>& model, const Eigen::Matrix<double, N, 1>& q,
                                          std::mt19937_64& rng)
{
  FrameKinematics<N> frames;
  forward_kinematics(model, q, frames);
  const auto point_on_link = [&](int c) {
    const LinkCapsule& link = model.capsules[static_cast<std::size_t>(c)];
    const double t = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    return ((1.0 - t) * frames.origin[static_cast<std::size_t>(link.from_frame)] +
            t * frames.origin[static_cast<std::size_t>(link.to_frame)])
        .eval();
  };
  std::uniform_int_distribution<int> link(0, C - 1);
  CollisionWorld<4, 8> world;
  const Eigen::Vector3d v(0.05, -0.1, 0.02);
  EXPECT_EQ(world.add(Obstacle::of(Sphere{point_on_link(link(rng)) + random_offset(rng, 0.12, 0.3), 0.05})),
            collision::WorldStatus::ok);
  EXPECT_EQ(world.add(Obstacle::of(Sphere{point_on_link(link(rng)) + random_offset(rng, 0.12, 0.3), 0.08}, v)),
            collision::WorldStatus::ok);
  const Eigen::Vector3d c = point_on_link(link(rng)) + random_offset(rng, 0.15, 0.3);
  EXPECT_EQ(world.add(Obstacle::of(Capsule{c, c + random_offset(rng, 0.1, 0.3), 0.03})), collision::WorldStatus::ok);
  RoundedBox box;
  box.centre = point_on_link(link(rng)) + random_offset(rng, 0.2, 0.35);
  box.rotation = Eigen::Quaterniond(Eigen::Vector4d::Random()).normalized().toRotationMatrix();
  box.half_extents = {0.1, 0.05, 0.08};
  box.radius = 0.01;
  EXPECT_EQ(world.add(Obstacle::of(box, v)), collision::WorldStatus::ok);
  return world;
}

// Step 1e-6: truncation h^2 l''' / 6 ~ 1e-12 and round-off eps l / h ~ 1e-13 are both far below
// 1e-6 of gradients of size 1e-3..1; the floor keeps nearly inactive configurations meaningful.
constexpr double kGradientTolerance = 1e-6;
constexpr double kGradientFloor = 1e-4;

template <int N, int M, int C>
void expect_gradient_matches_central_differences(const RobotModel<N, M, C>& model, unsigned seed,
                                                 const CollisionAvoidanceSettings& settings, bool self_pairs)
{
  std::mt19937_64 rng(seed);
  int active = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix<double, N, 1> q = random_configuration(model, rng);
    CollisionWorld<4, 8> world = obstacles_near_links(model, q, rng);
    if (self_pairs) {
      EXPECT_EQ(world.add_self_pairs(collision::panda_self_collision_pairs), collision::WorldStatus::ok);
    }
    const double time = 0.7;
    Eigen::Matrix<double, N, 1> analytic;
    const double l = cost_at(model, q, world, time, settings, &analytic);
    const Eigen::Matrix<double, N, 1> reference = pkc::test::central_difference_gradient<N>(
        [&](const Eigen::Matrix<double, N, 1>& x) { return cost_at(model, x, world, time, settings, nullptr); }, q);
    active += l > 0.0 ? 1 : 0;
    EXPECT_LT(pkc::test::relative_error(analytic, reference, kGradientFloor), kGradientTolerance)
        << "trial " << trial << "\nanalytic  " << analytic.transpose() << "\nreference " << reference.transpose();
  }
  EXPECT_GT(active, 150);  // the check is not vacuous
}

TEST(CollisionAvoidance, GradientMatchesCentralDifferencesForPanda)
{
  expect_gradient_matches_central_differences(models::panda(), 31, CollisionAvoidanceSettings{}, false);
}

TEST(CollisionAvoidance, GradientWithSelfCollisionPairsMatchesCentralDifferencesForPanda)
{
  CollisionAvoidanceSettings settings;
  settings.self_collision = true;
  settings.self_activation_distance = 0.15;  // active on most random poses
  expect_gradient_matches_central_differences(models::panda(), 32, settings, true);
}

TEST(CollisionAvoidance, GradientMatchesCentralDifferencesForPlanar4)
{
  expect_gradient_matches_central_differences(models::planar4(), 33, CollisionAvoidanceSettings{}, false);
}

TEST(CollisionAvoidance, SinglePairCostAndGradientFollowEq26)
{
  // planar4 stretched along x: link 1 spans (0, 0)-(0.4, 0); a sphere above its middle.
  constexpr auto model = models::planar4();
  CollisionWorld<1, 0> world;
  ASSERT_EQ(world.add(Obstacle::of(Sphere{{0.2, 0.2, 0.0}, 0.05})), collision::WorldStatus::ok);
  Eigen::Matrix<double, 4, 1> gradient;
  const double l = cost_at(model, Eigen::Matrix<double, 4, 1>::Zero().eval(), world, 0.0, CollisionAvoidanceSettings{},
                           &gradient);
  // d = 0.2 - 0.05 - 0.04 = 0.11 (link 2's nearest point, (0.4, 0), is 0.19 away: inactive).
  EXPECT_NEAR(l, 0.04 * 0.04 * 0.04, 1e-15);
  // Turning joint 1 moves the witness (0.2, 0) at (0, 0.2) per rad straight at the sphere:
  // dd/dq1 = -0.2, dl/dq1 = -3 (d_a - d)^2 dd/dq1.
  EXPECT_NEAR(gradient(0), 3.0 * 0.04 * 0.04 * 0.2, 1e-15);
  EXPECT_NEAR(gradient.tail<3>().norm(), 0.0, 1e-15);
}

TEST(CollisionAvoidance, VanishesBeyondTheActivationDistance)
{
  constexpr auto model = models::planar4();
  CollisionWorld<1, 0> world;
  ASSERT_EQ(world.add(Obstacle::of(Sphere{{0.2, 0.2 + 0.15 + 0.09 + 1e-9, 0.0}, 0.05})), collision::WorldStatus::ok);
  Eigen::Matrix<double, 4, 1> gradient = Eigen::Matrix<double, 4, 1>::Ones();
  EXPECT_EQ(cost_at(model, Eigen::Matrix<double, 4, 1>::Zero().eval(), world, 0.0, CollisionAvoidanceSettings{}, &gradient),
            0.0);
  EXPECT_EQ(gradient, (Eigen::Matrix<double, 4, 1>::Zero()));
}

TEST(CollisionAvoidance, MovingObstacleCostEqualsTheStaticCostAtItsPredictedPosition)
{
  constexpr auto model = models::panda();
  std::mt19937_64 rng(34);
  const Eigen::Matrix<double, 7, 1> q = random_configuration(model, rng);
  const CollisionWorld<4, 8> moving = obstacles_near_links(model, q, rng);
  // The predicted world is built by hand, each shape moved by v t, not by Obstacle::at, which is
  // what the cost under test calls.
  CollisionWorld<4, 8> predicted;
  int moving_count = 0;
  for (int j = 0; j < moving.obstacle_count(); ++j) {
    Obstacle o = moving.obstacle(j);
    const Eigen::Vector3d shift = 1.3 * o.velocity;
    moving_count += o.velocity.norm() > 0.0 ? 1 : 0;
    o.sphere.centre += shift;
    o.capsule.a += shift;
    o.capsule.b += shift;
    o.box.centre += shift;
    o.velocity.setZero();
    ASSERT_EQ(predicted.add(o), collision::WorldStatus::ok);
  }
  ASSERT_GT(moving_count, 0);
  Eigen::Matrix<double, 7, 1> g_moving;
  Eigen::Matrix<double, 7, 1> g_predicted;
  const CollisionAvoidanceSettings settings;
  EXPECT_EQ(cost_at(model, q, moving, 1.3, settings, &g_moving), cost_at(model, q, predicted, 0.0, settings, &g_predicted));
  EXPECT_EQ(g_moving, g_predicted);
}

TEST(CollisionAvoidance, SelfPairsCountOnlyWhenEnabled)
{
  constexpr auto model = models::panda();
  // q4 near its lower limit folds the forearm back onto the upper arm; the hand comes close to
  // the upper arm and base.
  Eigen::Matrix<double, 7, 1> q;
  q << 0.0, 0.3, 0.0, -3.0, 0.0, 0.5, 0.0;
  CollisionWorld<1, 8> world;
  ASSERT_EQ(world.add_self_pairs(collision::panda_self_collision_pairs), collision::WorldStatus::ok);
  CollisionAvoidanceSettings settings;
  EXPECT_EQ(cost_at(model, q, world, 0.0, settings, nullptr), 0.0);
  settings.self_collision = true;
  EXPECT_GT(cost_at(model, q, world, 0.0, settings, nullptr), 0.0);
}

TEST(CollisionAvoidance, CostAndGradientAllocateNothing)
{
  constexpr auto model = models::panda();
  std::mt19937_64 rng(35);
  const Eigen::Matrix<double, 7, 1> q = random_configuration(model, rng);
  CollisionWorld<4, 8> world = obstacles_near_links(model, q, rng);
  ASSERT_EQ(world.add_self_pairs(collision::panda_self_collision_pairs), collision::WorldStatus::ok);
  CollisionAvoidanceSettings settings;
  settings.self_collision = true;
  FrameKinematics<7> frames;
  Eigen::Matrix<double, 7, 1> gradient;
  double l = 0.0;
  {
    const pkc::test::NoHeapScope no_heap;
    forward_kinematics(model, q, frames);
    l = collision_avoidance_cost(model, frames, world, 0.4, settings, &gradient);
    EXPECT_EQ(no_heap.allocations(), 0U);
  }
  EXPECT_GT(l, 0.0);
}

}  // namespace
}  // namespace pkc
