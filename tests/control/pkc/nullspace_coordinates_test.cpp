// Nullspace coordinates with more than one basis vector: the basis of each horizon turned towards
// the previous one (so that coordinates and the warm BFGS model carry over), and the planar arm's
// PKC in MPC mode with two coordinates per node against the same PKC in joint space.

#include "control/ik/nullspace_basis.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/executed_motion.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/pkc/receding_horizon.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "control/scenarios/panda_manipulability.hpp"
#include "tests/control/random_configuration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace pkc {
namespace {

constexpr auto panda = models::panda();
constexpr auto planar = models::planar4();
using Vec4 = Eigen::Vector4d;
using PlanarBasis = Eigen::Matrix<double, 4, 2>;

PlanarBasis planar_basis(const Vec4& q)
{
  ChainEvaluation<4, 2> e;
  evaluate_chain(planar, q, PseudoInverseSettings{}, Derivatives::none, e);
  PlanarBasis Z;
  EXPECT_TRUE(nullspace_basis<2>(e.pinv.nullspace, Z));
  return Z;
}

double max_abs(const Eigen::MatrixXd& m) { return m.lpNorm<Eigen::Infinity>(); }

TEST(NullspaceBasis, AlignedToABasisOfTheSameNullspaceItBecomesThatBasis)
{
  SplitMix64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const PlanarBasis Z = planar_basis(test::random_configuration(planar, rng, 1e-2));
    const double angle = rng.uniform(-M_PI, M_PI);
    Eigen::Matrix2d turn;
    turn << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
    for (const double mirror : {1.0, -1.0}) {
      PlanarBasis other = Z * turn * Eigen::Vector2d(1.0, mirror).asDiagonal();
      align_nullspace_basis(Z, other);
      EXPECT_LT(max_abs(other - Z), 1e-12) << "trial " << trial << ", mirror " << mirror;
    }
  }
  ChainEvaluation<7, 6> e;
  evaluate_chain(panda, Eigen::Matrix<double, 7, 1>(panda.q_comfort.data()), PseudoInverseSettings{},
                 Derivatives::none, e);
  Eigen::Matrix<double, 7, 1> z;
  ASSERT_TRUE(nullspace_basis<1>(e.pinv.nullspace, z));
  Eigen::Matrix<double, 7, 1> flipped = -z;
  align_nullspace_basis(z, flipped);
  EXPECT_EQ(flipped, z) << "one basis vector: only the sign can differ";
}

// Along a motion the bases Gram–Schmidt picks jump where its pivot changes; aligned, each basis
// differs from the one before only as far as the nullspace turns, and spans the same nullspace.
TEST(NullspaceBasis, AlignedAlongAMotionItTurnsOnlyAsFarAsTheNullspace)
{
  const Vec4 q_a(-1.2, 0.9, -0.8, 1.1);
  const Vec4 q_b(1.0, -1.0, 1.1, -0.9);
  constexpr int steps = 400;
  PlanarBasis aligned = planar_basis(q_a);
  PlanarBasis picked = aligned;
  double largest_pick_jump = 0.0;
  double largest_aligned_ratio = 0.0;
  for (int k = 1; k <= steps; ++k) {
    const Vec4 q = q_a + (q_b - q_a) * k / steps;
    const PlanarBasis Z = planar_basis(q);
    largest_pick_jump = std::max(largest_pick_jump, max_abs(Z - picked));
    picked = Z;
    PlanarBasis next = Z;
    align_nullspace_basis(aligned, next);
    EXPECT_LT(max_abs(next * next.transpose() - Z * Z.transpose()), 1e-12) << "the same nullspace, step " << k;
    EXPECT_LT(max_abs(next.transpose() * next - Eigen::Matrix2d::Identity()), 1e-12) << "orthonormal, step " << k;
    largest_aligned_ratio = std::max(largest_aligned_ratio, max_abs(next - aligned) / ((q_b - q_a) / steps).norm());
    aligned = next;
  }
  ASSERT_GT(largest_pick_jump, 0.5) << "on this motion Gram–Schmidt alone changes its pivot";
  EXPECT_LT(largest_aligned_ratio, 3.0) << "the change of the aligned basis per radian of motion";
}

// A planar arm's task (2 of 4 joints) leaves a two-dimensional nullspace: the PKC with two
// coordinates per node, warm-started across horizons in aligned bases, executes nearly the
// motion of the joint-space PKC (a restriction to each horizon's start nullspace), keeps the
// continuity constraint and solves every horizon.
using PlanarObjective = WeightedObjective<4, 2, 4>;
constexpr int kNodes = 11;  // T_PKC = 1 s
constexpr LimitRows kLimits{true, true, false};
template <ControlCoordinates Coordinates>
using PlanarController =
    PredictiveController<models::Planar4, kNodes, IkLevel::velocity, kLimits, PlanarObjective, Coordinates>;
using Motion = ExecutedMotion<models::Planar4, IkLevel::velocity, PlanarObjective>;

const PlanarObjective kCost{{4.0, 2.0, 1.0, 0.0, 0.3}};  // 4 l_Jla + 2 l_Cmf + l_u, as benchmark B1

struct PlanarRun {
  double cost = 0.0;
  RecedingHorizonStats stats;
  int continuity_violations = 0;
  double largest_basis_change = 0.0;
};

template <ControlCoordinates Coordinates>
PlanarRun run_planar_mpc()
{
  // The B3 controller's SQP tolerances and iteration limit; the ASC gain of this cost's scale.
  PredictiveControllerSettings s = scenarios::panda_manipulability::controller_settings(InitialGuess::shifted_previous);
  s.asc_gain = 1.0;
  auto controller = std::make_unique<PlanarController<Coordinates>>(planar, kCost, PkcSettings{}, s);
  const Vec4 q0(0.3, 1.0, -0.9, 0.8);
  Motion motion(planar, kCost, PkcSettings{}, q0, 1e-3);
  FrameKinematics<4> frames;
  forward_kinematics(planar, q0, frames);
  TaskPose start;
  start.position = frames.origin[5];
  const StraightLineTrajectory<2> line(start, start.position + Eigen::Vector3d(-0.35, -0.45, 0.0), 4.0);
  PlanarRun run;
  NullspacePlan<4, kNodes> previous{};
  PlanarBasis basis = PlanarBasis::Zero();
  auto solve_hook = [&](int, auto&& solve) {
    const PlannerStatus status = solve();
    if constexpr (Coordinates == ControlCoordinates::nullspace_basis) {
      if (previous.node_count > 0) {
        run.largest_basis_change = std::max(run.largest_basis_change, max_abs(controller->basis() - basis));
      }
      basis = controller->basis();
    }
    if (status == PlannerStatus::done && previous.node_count > 0 &&
        interpolate(previous, controller->plan().start_ns) != controller->plan().u[0]) {
      ++run.continuity_violations;
    }
    if (status == PlannerStatus::done) {
      previous = controller->plan();
    }
    return status;
  };
  run.stats = run_receding_horizon(*controller, motion, line, 4.0, 1e-3, 100, solve_hook, [](const Motion&) {});
  run.cost = motion.cost();
  return run;
}

TEST(NullspaceCoordinates, APlanarArmWithTwoCoordinatesPerNodeMovesLikeTheJointSpacePkc)
{
  const PlanarRun joint_space = run_planar_mpc<ControlCoordinates::joint_space>();
  const PlanarRun nullspace = run_planar_mpc<ControlCoordinates::nullspace_basis>();
  static_assert(PlanarController<ControlCoordinates::nullspace_basis>::Nlp::num_variables == 2 * (kNodes - 1));
  ASSERT_EQ(joint_space.stats.cycles, 40);
  EXPECT_EQ(joint_space.stats.failed_solves, 0);
  EXPECT_EQ(nullspace.stats.cycles, 40);
  EXPECT_EQ(nullspace.stats.failed_solves, 0);
  EXPECT_EQ(nullspace.continuity_violations, 0);
  EXPECT_NEAR(nullspace.cost, joint_space.cost, 0.01 * joint_space.cost);
  // Consecutive horizons' bases, aligned; Gram–Schmidt alone changes its pivot on this motion,
  // which turns the basis by more than 1.
  EXPECT_LT(nullspace.largest_basis_change, 0.25);
}

}  // namespace
}  // namespace pkc
