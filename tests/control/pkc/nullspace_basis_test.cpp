// Nullspace coordinates for the PKC: the basis of null(J), the shooting problem in those
// coordinates (values, analytic derivatives against central differences and the sweep in the
// basis against the joint-space derivatives times Z), and the B3 controller solved in them.

#include "control/ik/nullspace_basis.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/nullspace_basis_problem.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "control/scenarios/panda_manipulability.hpp"
#include "tests/control/pkc/test_horizon.hpp"
#include "tests/control/random_configuration.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/gradient_check.hpp"
#include "tests/support/nlp_evaluation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

namespace pkc {
namespace {

constexpr auto panda = models::panda();
constexpr auto planar = models::planar4();

template <int R, int N, int M, int C>
void expect_orthonormal_nullspace_basis(const RobotModel<N, M, C>& model, std::uint64_t seed)
{
  SplitMix64 rng(seed);
  ChainEvaluation<N, M> e;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix<double, N, 1> q = test::random_configuration(model, rng, 1e-2);
    evaluate_chain(model, q, PseudoInverseSettings{}, Derivatives::none, e);
    Eigen::Matrix<double, N, R> Z;
    ASSERT_TRUE(nullspace_basis<R>(e.pinv.nullspace, Z));
    EXPECT_LT((Z.transpose() * Z - Eigen::Matrix<double, R, R>::Identity()).template lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_LT((e.J * Z).template lpNorm<Eigen::Infinity>(), 1e-10);
    EXPECT_LT((e.pinv.nullspace * Z - Z).template lpNorm<Eigen::Infinity>(), 1e-10);
  }
}

TEST(NullspaceBasis, IsAnOrthonormalBasisOfTheNullspaceOfTheJacobian)
{
  expect_orthonormal_nullspace_basis<1>(panda, 11);
  expect_orthonormal_nullspace_basis<2>(planar, 12);
}

TEST(NullspaceBasis, RefusesAProjectorWithoutTheRankOfANullspace)
{
  Eigen::Matrix<double, 4, 2> Z;
  EXPECT_FALSE(nullspace_basis<2>(Eigen::Matrix4d::Zero().eval(), Z));
  const Eigen::Vector4d v = Eigen::Vector4d(1.0, 2.0, 3.0, 4.0).normalized();
  const Eigen::Matrix4d rank_one = v * v.transpose();  // a second column would be rounding noise
  EXPECT_FALSE(nullspace_basis<2>(rank_one, Z));
  Eigen::Matrix<double, 4, 1> z;
  ASSERT_TRUE(nullspace_basis<1>(rank_one, z));
  EXPECT_NEAR(std::abs(z.col(0).dot(v)), 1.0, 1e-14);
}

// A 6-node Panda horizon with the B3 limits and a cost with every term.
using Objective = WeightedObjective<7, 6, 6>;
using Shooting = ShootingProblem<models::Panda, 6, IkLevel::velocity, LimitRows{true, true, true}, true, Objective>;
using InBasis = NullspaceBasisProblem<Shooting, 1>;

struct Fixture {
  Shooting shooting{panda, Objective{{4.0, 2.0, 1.0, -1.0, 0.3}}, PkcSettings{}};
  InBasis problem{shooting};

  Fixture()
  {
    test::set_up_horizon(shooting.horizon(), panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 6);
    ChainEvaluation<7, 6> e;
    evaluate_chain(panda, shooting.horizon().q_initial, PseudoInverseSettings{}, Derivatives::none, e);
    InBasis::Basis Z;
    EXPECT_TRUE(nullspace_basis<1>(e.pinv.nullspace, Z));
    problem.set_basis(Z);
  }
};

InBasis::X random_coordinates(std::uint64_t seed)
{
  SplitMix64 rng(seed);
  InBasis::X r;
  for (int i = 0; i < InBasis::num_variables; ++i) {
    r(i) = rng.uniform(-1.0, 1.0);
  }
  return r;
}

TEST(NullspaceBasisProblem, HasTheValuesOfTheShootingProblemAtTheControlsZr)
{
  auto fx = std::make_unique<Fixture>();
  const InBasis::X r = random_coordinates(3);
  Shooting::X u;
  fx->problem.to_controls(r, u);
  auto in_basis = std::make_unique<test::NlpEvaluation<InBasis>>();
  auto joint = std::make_unique<test::NlpEvaluation<Shooting>>();
  ASSERT_TRUE(in_basis->functions(fx->problem, r));
  ASSERT_TRUE(joint->functions(fx->shooting, u));
  EXPECT_EQ(in_basis->f, joint->f);
  EXPECT_EQ(in_basis->g, joint->g);
  InBasis::X back;
  fx->problem.to_coordinates(u, back);
  EXPECT_LT((back - r).lpNorm<Eigen::Infinity>(), 1e-15);
}

TEST(NullspaceBasisProblem, AnalyticDerivativesMatchCentralDifferences)
{
  auto fx = std::make_unique<Fixture>();
  for (std::uint64_t seed = 5; seed < 8; ++seed) {
    const InBasis::X r = random_coordinates(seed);
    auto ev = std::make_unique<test::NlpEvaluation<InBasis>>();
    ASSERT_TRUE(ev->functions(fx->problem, r));
    ASSERT_TRUE(ev->gradients(fx->problem, r));
    const InBasis::X numeric_grad = test::central_difference_gradient<InBasis::num_variables>(
        [&](const InBasis::X& x) {
          test::NlpEvaluation<InBasis> at;
          EXPECT_TRUE(at.functions(fx->problem, x));
          return at.f;
        },
        r);
    EXPECT_LT(test::relative_error(ev->grad, numeric_grad, 1e-3), 1e-6) << "seed " << seed;
    const auto numeric_dg = test::central_difference_jacobian<InBasis::num_inequality, InBasis::num_variables>(
        [&](const InBasis::X& x, optim::Vector<InBasis::num_inequality>& g) {
          test::NlpEvaluation<InBasis> at;
          EXPECT_TRUE(at.functions(fx->problem, x));
          g = at.g;
        },
        r);
    // Each limit kind against its own scale (positions, velocities, accelerations).
    constexpr int N = Shooting::N;
    constexpr std::array<int, 3> kind_rows{N * Shooting::position_nodes, N * Shooting::velocity_nodes,
                                           N * Shooting::acceleration_nodes};
    EXPECT_LT(test::relative_error_per_block(ev->dg, numeric_dg, kind_rows, 1e-3), 1e-5) << "seed " << seed;
    auto one_pass = std::make_unique<test::NlpEvaluation<InBasis>>();
    ASSERT_TRUE(one_pass->one_pass(fx->problem, r));
    EXPECT_EQ(one_pass->grad, ev->grad);
    EXPECT_EQ(one_pass->dg, ev->dg);
  }
}

// The sweep in the basis against the algebra it replaces: per node, the joint-space block column
// times Z (and grad_u times Z). Both levels, both objective gradients, with the continuity
// constraint and idle nodes, R = 1 (Panda) and R = 2 (planar4).
template <typename P, int R, typename Model>
void expect_basis_derivatives_are_the_joint_ones_times_z(const Model& model, const auto& cost,
                                                         int node_count, ObjectiveGradient method)
{
  constexpr int N = P::N;
  constexpr int nodes = P::free_nodes;
  constexpr int ni = P::num_inequality;
  auto p = std::make_unique<P>(model, cost, PkcSettings{});
  test::set_up_horizon(p->horizon(), model, Eigen::Vector3d(0.5, 0.6, 0.2), 2.0, node_count);
  p->set_objective_gradient(method);
  ChainEvaluation<N, Model::task_dim> e;
  evaluate_chain(model, p->horizon().q_initial, PseudoInverseSettings{}, Derivatives::none, e);
  Eigen::Matrix<double, N, R> Z;
  ASSERT_TRUE(nullspace_basis<R>(e.pinv.nullspace, Z));
  SplitMix64 rng(17);
  typename P::X u;
  for (int k = 0; k < nodes; ++k) {
    Eigen::Matrix<double, R, 1> r;
    for (int i = 0; i < R; ++i) {
      r(i) = rng.uniform(-1.0, 1.0);
    }
    u.template segment<N>(k * N) = Z * r;
  }
  auto joint = std::make_unique<test::NlpEvaluation<P>>();
  ASSERT_TRUE(joint->functions(*p, u));
  ASSERT_TRUE(joint->gradients(*p, u));
  auto grad_r = std::make_unique<typename P::template BasisX<R>>();
  auto dg_r = std::make_unique<typename P::template BasisJacobian<R>>();
  ASSERT_TRUE(p->evaluate_gradients_in_basis(u, Z, *grad_r, *dg_r));
  auto expected_dg = std::make_unique<optim::Matrix<ni, nodes * R>>();
  typename P::template BasisX<R> expected_grad;
  for (int k = 0; k < nodes; ++k) {
    expected_dg->template middleCols<R>(k * R) = joint->dg.template middleCols<N>(k * N) * Z;
    expected_grad.template segment<R>(k * R) = Z.transpose() * joint->grad.template segment<N>(k * N);
  }
  const double scale = std::max(1.0, expected_dg->template lpNorm<Eigen::Infinity>());
  EXPECT_LT((*dg_r - *expected_dg).template lpNorm<Eigen::Infinity>(), 1e-12 * scale);
  EXPECT_LT((*grad_r - expected_grad).template lpNorm<Eigen::Infinity>(),
            1e-12 * std::max(1.0, expected_grad.template lpNorm<Eigen::Infinity>()));
  double f = 0.0;
  optim::Vector<ni> g;
  auto one_pass_grad = std::make_unique<typename P::template BasisX<R>>();
  auto one_pass_dg = std::make_unique<typename P::template BasisJacobian<R>>();
  ASSERT_TRUE(p->evaluate_functions_and_gradients_in_basis(u, Z, f, g, *one_pass_grad, *one_pass_dg));
  EXPECT_EQ(f, joint->f);
  EXPECT_EQ(g, joint->g);
  EXPECT_EQ(*one_pass_grad, *grad_r);
  EXPECT_EQ(*one_pass_dg, *dg_r);
}

using PlanarObjective = WeightedObjective<4, 2, 4>;
const PlanarObjective kPlanarCost{{4.0, 2.0, 1.0, -0.5, 0.3}};
const Objective kPandaCost{{4.0, 2.0, 1.0, -1.0, 0.3}};
constexpr LimitRows kAllLimits{true, true, true};

TEST(ShootingProblemInABasis, VelocityLevelSweepEqualsTheJointSpaceDerivativesTimesZ)
{
  using Panda = ShootingProblem<models::Panda, 6, IkLevel::velocity, kAllLimits, true, Objective>;
  using Planar = ShootingProblem<models::Planar4, 8, IkLevel::velocity, kAllLimits, true, PlanarObjective>;
  for (const ObjectiveGradient method : {ObjectiveGradient::adjoint, ObjectiveGradient::forward_sensitivity}) {
    expect_basis_derivatives_are_the_joint_ones_times_z<Panda, 1>(panda, kPandaCost, 6, method);
    expect_basis_derivatives_are_the_joint_ones_times_z<Planar, 2>(planar, kPlanarCost, 8, method);
    expect_basis_derivatives_are_the_joint_ones_times_z<Planar, 2>(planar, kPlanarCost, 5, method);  // idle nodes
  }
}

TEST(ShootingProblemInABasis, AccelerationLevelSweepEqualsTheJointSpaceDerivativesTimesZ)
{
  using Panda = ShootingProblem<models::Panda, 6, IkLevel::acceleration, kAllLimits, true, Objective>;
  using Planar = ShootingProblem<models::Planar4, 8, IkLevel::acceleration, kAllLimits, false, PlanarObjective>;
  expect_basis_derivatives_are_the_joint_ones_times_z<Panda, 1>(panda, kPandaCost, 6,
                                                                ObjectiveGradient::forward_sensitivity);
  expect_basis_derivatives_are_the_joint_ones_times_z<Planar, 2>(planar, kPlanarCost, 8,
                                                                 ObjectiveGradient::forward_sensitivity);
  expect_basis_derivatives_are_the_joint_ones_times_z<Planar, 2>(planar, kPlanarCost, 6,
                                                                 ObjectiveGradient::forward_sensitivity);
}

// The B3 controller in nullspace coordinates: one variable per node; its plans move the arm like
// the joint-space ones, and a warm horizon allocates nothing.
TEST(NullspaceCoordinates, TheB3ControllerPlansInTheBasisAndAllocatesNothingWhenWarm)
{
  namespace b3 = scenarios::panda_manipulability;
  using Vec7 = Eigen::Matrix<double, 7, 1>;
  auto controller = std::make_unique<b3::NullspaceController>(panda, b3::objective(), PkcSettings{},
                                                              b3::controller_settings(InitialGuess::shifted_previous));
  static_assert(b3::NullspaceController::Nlp::num_variables == 14, "u_2..u_15, one coordinate each");
  const StraightLineTrajectory<6> line = b3::trajectory();
  const Vec7 q0 = b3::start();
  ASSERT_EQ(controller->solve(line, 0.0, q0, Vec7::Zero(), Vec7::Zero()), PlannerStatus::done);
  ChainEvaluation<7, 6> e;
  evaluate_chain(panda, q0, PseudoInverseSettings{}, Derivatives::none, e);
  for (int k = 1; k < 15; ++k) {
    const Vec7& u = controller->plan().u[static_cast<std::size_t>(k)];
    EXPECT_LT((e.pinv.nullspace * u - u).lpNorm<Eigen::Infinity>(), 1e-10) << "node " << k;
  }
  const Vec7 u_applied = controller->plan().u[1];
  const test::NoHeapScope scope;
  const PlannerStatus status = controller->solve(line, 0.1, q0, Vec7::Zero(), u_applied);
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_EQ(status, PlannerStatus::done);
  EXPECT_EQ(controller->plan().u[0], u_applied) << "the continuity constraint";
  // The start the SQP got is the guess in the basis, and so is what initial_guess() shows.
  evaluate_chain(panda, q0, PseudoInverseSettings{}, Derivatives::none, e);
  for (int k = 0; k < 14; ++k) {
    const Vec7 u = controller->initial_guess().segment<7>(7 * k);
    EXPECT_LT((e.pinv.nullspace * u - u).lpNorm<Eigen::Infinity>(), 1e-10) << "node " << k + 1;
  }
}

}  // namespace
}  // namespace pkc
