// Direct shooting: analytic objective gradient and limit Jacobian against central differences,
// on both IK levels, with and without the continuity constraint; adjoint = forward sensitivities;
// one pass of functions and derivatives = the two passes, bit for bit; a single active node has
// no acceleration, as in collocation.

#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/collocation_problem.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "tests/control/pkc/test_horizon.hpp"
#include "tests/support/combined_evaluation_check.hpp"
#include "tests/support/gradient_check.hpp"
#include "tests/support/nlp_evaluation.hpp"
#include "tests/control/random_configuration.hpp"
#include "optim/splitmix64.hpp"

#include <gtest/gtest.h>

#include <array>
#include <memory>

namespace pkc {
namespace {

constexpr auto planar = models::planar4();
constexpr auto panda = models::panda();
constexpr LimitRows kAllLimits{true, true, true};

template <typename Problem>
void set_up_horizon(Problem& p, const auto& model, const Eigen::Vector3d& goal, double T, int node_count)
{
  test::set_up_horizon(p.horizon(), model, goal, T, node_count);
}
// Rows of each limit kind of the Jacobian: positions, velocities, accelerations.
template <typename Problem>
constexpr std::array<int, 3> limit_kind_rows()
{
  constexpr int N = Problem::N;
  return {N * Problem::position_nodes, N * Problem::velocity_nodes, N * Problem::acceleration_nodes};
}

template <typename Problem>
std::unique_ptr<optim::Matrix<Problem::num_inequality, Problem::num_variables>>
central_difference_limit_jacobian(Problem& p, const typename Problem::X& x)
{
  using X = typename Problem::X;
  constexpr int ni = Problem::num_inequality;
  auto jacobian = std::make_unique<optim::Matrix<ni, Problem::num_variables>>();
  *jacobian = test::central_difference_jacobian<ni, Problem::num_variables>(
      [&](const X& xs, optim::Vector<ni>& out) {
        double fs = 0.0;
        optim::Vector<0> c;
        p.evaluate_functions(xs, fs, c, out);
      },
      x);
  return jacobian;
}

template <typename Problem>
void check_derivatives(Problem& p, std::uint64_t seed)
{
  using X = typename Problem::X;
  constexpr int nx = Problem::num_variables;
  constexpr int ni = Problem::num_inequality;
  SplitMix64 rng(seed);
  X x = test::random_vector<nx>(rng, 0.5);
  double f = 0.0;
  optim::Vector<0> c;
  optim::Matrix<0, nx> dc;
  auto g = std::make_unique<optim::Vector<ni>>();
  auto dg = std::make_unique<optim::Matrix<ni, nx>>();
  X grad;
  p.set_objective_gradient(ObjectiveGradient::forward_sensitivity);
  ASSERT_TRUE(p.evaluate_functions(x, f, c, *g));
  ASSERT_TRUE(p.evaluate_gradients(x, grad, dc, *dg));
  test::expect_one_pass_equals_two(p, x);

  const X numeric_grad = test::central_difference_gradient<nx>(
      [&](const X& xs) {
        double fs = 0.0;
        optim::Vector<ni> gs;
        p.evaluate_functions(xs, fs, c, gs);
        return fs;
      },
      x);
  EXPECT_LT(test::relative_error(grad, numeric_grad, 1e-3), 1e-6);

  // Each limit kind against its own scale: on acceleration level the position rows are fifty
  // times smaller than the acceleration rows, on velocity level a hundred times.
  if constexpr (ni > 0) {
    const auto numeric_dg = central_difference_limit_jacobian(p, x);
    EXPECT_LT(test::relative_error_per_block(*dg, *numeric_dg, limit_kind_rows<Problem>(), 1e-3), 1e-5);
  }

  // The adjoint sweep gives the same objective gradient (velocity level).
  if constexpr (Problem::velocity_level) {
    p.set_objective_gradient(ObjectiveGradient::adjoint);
    X grad_adjoint;
    ASSERT_TRUE(p.evaluate_functions(x, f, c, *g));
    ASSERT_TRUE(p.evaluate_gradients(x, grad_adjoint, dc, *dg));
    test::expect_one_pass_equals_two(p, x);
    EXPECT_LT((grad_adjoint - grad).template lpNorm<Eigen::Infinity>(), 1e-12 * std::max(1.0, grad.norm()));
  }
}

using PlanarObjective = WeightedObjective<4, 2, 4>;
using PandaObjective = WeightedObjective<7, 6, 6>;
const PlanarObjective kPlanarCost{{4.0, 2.0, 1.0, -0.5, 0.3}};
const PandaObjective kPandaCost{{0.0, 0.0, 0.001, -1.0, 0.3}};

TEST(ShootingProblem, VelocityLevelDerivativesMatchCentralDifferencesPlanar)
{
  using P = ShootingProblem<models::Planar4, 8, IkLevel::velocity, kAllLimits, false, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  check_derivatives(*p, 1);
}

TEST(ShootingProblem, VelocityLevelDerivativesWithContinuityAndIdleNodes)
{
  using P = ShootingProblem<models::Planar4, 10, IkLevel::velocity, kAllLimits, true, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 7);
  check_derivatives(*p, 2);
}

TEST(ShootingProblem, AccelerationLevelDerivativesMatchCentralDifferencesPlanar)
{
  using P = ShootingProblem<models::Planar4, 8, IkLevel::acceleration, kAllLimits, true, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  check_derivatives(*p, 3);
}

TEST(ShootingProblem, AccelerationLevelDerivativesWithoutContinuityPlanar)
{
  using P = ShootingProblem<models::Planar4, 8, IkLevel::acceleration, kAllLimits, false, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  check_derivatives(*p, 7);
}

// The check above on its own Jacobian: the planar acceleration-level position rows are at most
// 0.016, the acceleration rows 0.78. Every position row 4e-4 too large, forty times the bound,
// stays below 1e-5 of the whole matrix's largest entry; per limit kind it is 4e-4.
TEST(ShootingProblem, PerKindJacobianCheckCatchesAPositionRowErrorTheWholeMatrixCheckMisses)
{
  using P = ShootingProblem<models::Planar4, 8, IkLevel::acceleration, kAllLimits, false, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  SplitMix64 rng(7);
  const P::X x = test::random_vector<P::num_variables>(rng, 0.5);
  auto at = std::make_unique<test::NlpEvaluation<P>>();
  ASSERT_TRUE(at->functions(*p, x) && at->gradients(*p, x));
  const auto numeric_dg = central_difference_limit_jacobian(*p, x);
  ASSERT_LT(test::relative_error_per_block(at->dg, *numeric_dg, limit_kind_rows<P>(), 1e-3), 1e-5);
  at->dg.topRows<P::N * P::position_nodes>() *= 1.0004;
  EXPECT_LT(test::relative_error(at->dg, *numeric_dg, 1e-3), 1e-5);
  EXPECT_NEAR(test::relative_error_per_block(at->dg, *numeric_dg, limit_kind_rows<P>(), 1e-3), 4e-4, 1e-6);
}

TEST(ShootingProblem, AccelerationLevelDerivativesWithContinuityAndIdleNodes)
{
  using P = ShootingProblem<models::Planar4, 10, IkLevel::acceleration, kAllLimits, true, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 7);
  check_derivatives(*p, 6);
}

TEST(ShootingProblem, VelocityLevelDerivativesMatchCentralDifferencesPanda)
{
  using P = ShootingProblem<models::Panda, 6, IkLevel::velocity, kAllLimits, true, PandaObjective>;
  auto p = std::make_unique<P>(panda, kPandaCost, PkcSettings{});
  set_up_horizon(*p, panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 6);
  check_derivatives(*p, 4);
}

TEST(ShootingProblem, AccelerationLevelDerivativesMatchCentralDifferencesPanda)
{
  using P = ShootingProblem<models::Panda, 5, IkLevel::acceleration, kAllLimits, false, PandaObjective>;
  auto p = std::make_unique<P>(panda, kPandaCost, PkcSettings{});
  set_up_horizon(*p, panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 5);
  check_derivatives(*p, 5);
}

TEST(ShootingProblem, RowCountsMatchTheReferenceMpcSizeWithoutTheFixedFirstStep)
{
  // benchmarks.md B3: 98 variables (u_2..u_15, u_1 fixed) and 392 one-sided position and
  // velocity limits, 196 two-sided rows; of them the 7 position rows of the node after the fixed
  // control follow from the predicted state and u_1 alone, and are left out.
  using P = ShootingProblem<models::Panda, 15, IkLevel::velocity, LimitRows{true, true, false}, true, PandaObjective>;
  static_assert(P::num_variables == 98);
  static_assert(P::num_inequality == 196 - 7);
  SUCCEED();
}

// Every limit row of an active node depends on some variable (its central-difference row is not
// zero): a row no variable can change makes every QP inconsistent once the predicted state
// violates it, as near a limit that the last plan held active.
template <typename P>
void expect_every_limit_row_to_depend_on_a_variable(const auto& model)
{
  auto p = std::make_unique<P>(model, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, model, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  SplitMix64 rng(5);
  const typename P::X x = test::random_vector<P::num_variables>(rng, 0.5);
  const auto numeric_dg = central_difference_limit_jacobian(*p, x);
  for (int row = 0; row < P::num_inequality; ++row) {
    EXPECT_GT(numeric_dg->row(row).template lpNorm<Eigen::Infinity>(), 1e-9) << "row " << row;
  }
}

TEST(ShootingProblem, WithContinuityEveryLimitRowDependsOnAVariable)
{
  expect_every_limit_row_to_depend_on_a_variable<
      ShootingProblem<models::Planar4, 8, IkLevel::velocity, kAllLimits, true, PlanarObjective>>(planar);
  expect_every_limit_row_to_depend_on_a_variable<
      ShootingProblem<models::Planar4, 8, IkLevel::acceleration, kAllLimits, true, PlanarObjective>>(planar);
  expect_every_limit_row_to_depend_on_a_variable<
      ShootingProblem<models::Planar4, 8, IkLevel::acceleration, kAllLimits, false, PlanarObjective>>(planar);
}

// Each row is one joint's position, velocity or acceleration at one node, bounded by the model's
// limits while the node is active and unbounded beyond node_count.
TEST(ShootingProblem, LimitRowsAreTheSimulatedJointStatesWithinTheModelLimits)
{
  using P = ShootingProblem<models::Planar4, 10, IkLevel::velocity, kAllLimits, true, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  constexpr int active = 7;
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, active);
  SplitMix64 rng(6);
  const P::X x = test::random_vector<P::num_variables>(rng, 0.5);
  double f = 0.0;
  optim::Vector<0> c;
  optim::Vector<P::num_inequality> g;
  ASSERT_TRUE(p->evaluate_functions(x, f, c, g));
  optim::Vector<P::num_inequality> lower;
  optim::Vector<P::num_inequality> upper;
  p->inequality_bounds(lower, upper);
  const double h = p->horizon().h;
  int row = 0;
  for (int k = 2; k < 10; ++k, row += 4) {  // positions of nodes 2..K-1: q_1 follows from the fixed u_0
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(g(row + i), k < active ? p->q(k)(i) : 0.0) << "position node " << k;
      EXPECT_EQ(lower(row + i), k < active ? planar.q_min[i] : -INFINITY);
      EXPECT_EQ(upper(row + i), k < active ? planar.q_max[i] : INFINITY);
    }
  }
  for (int k = 1; k < 10; ++k, row += 4) {  // velocities of the free nodes 1..K-1
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(g(row + i), k < active ? p->qd(k)(i) : 0.0) << "velocity node " << k;
      EXPECT_EQ(upper(row + i), k < active ? planar.qd_max[i] : INFINITY);
      EXPECT_EQ(lower(row + i), k < active ? -planar.qd_max[i] : -INFINITY);
    }
  }
  for (int k = 0; k < 10; ++k, row += 4) {  // accelerations of every node, central differences
    for (int i = 0; i < 4; ++i) {
      if (k >= active) {
        EXPECT_EQ(g(row + i), 0.0);
        EXPECT_EQ(upper(row + i), INFINITY);
        continue;
      }
      const double expected = k == 0            ? (p->qd(1)(i) - p->qd(0)(i)) / h
                              : k == active - 1 ? (p->qd(k)(i) - p->qd(k - 1)(i)) / h
                                                : (p->qd(k + 1)(i) - p->qd(k - 1)(i)) / (2.0 * h);
      EXPECT_NEAR(g(row + i), expected, 1e-12) << "acceleration node " << k;
      EXPECT_EQ(upper(row + i), planar.qdd_max[i]);
      EXPECT_EQ(lower(row + i), -planar.qdd_max[i]);
    }
  }
  EXPECT_EQ(row, P::num_inequality);
}

TEST(ShootingProblem, ASingleActiveNodeHasNoAccelerationAsInCollocation)
{
  // One active node: no second velocity to difference. Its acceleration row, value and
  // derivative, is zero in both transcriptions, whatever the velocity there.
  using S = ShootingProblem<models::Planar4, 6, IkLevel::velocity, kAllLimits, false, PlanarObjective>;
  using C = CollocationProblem<models::Planar4, 6, IkLevel::velocity, kAllLimits, false, PlanarObjective>;
  auto shooting = std::make_unique<S>(planar, kPlanarCost, PkcSettings{});
  auto collocation = std::make_unique<C>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*shooting, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 1);
  set_up_horizon(*collocation, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 1);
  SplitMix64 rng(9);
  const S::X u = test::random_vector<S::num_variables>(rng, 0.5);
  C::X x;
  ASSERT_TRUE(collocation->initial_guess_from(u, x));
  test::NlpEvaluation<S> at_s;
  test::NlpEvaluation<C> at_c;
  ASSERT_TRUE(at_s.functions(*shooting, u) && at_s.gradients(*shooting, u));
  ASSERT_TRUE(at_c.functions(*collocation, x) && at_c.gradients(*collocation, x));
  ASSERT_GT(shooting->qd(0).norm(), 0.0);
  constexpr int s_row = 4 * (S::position_nodes + S::velocity_nodes);
  constexpr int c_row = 4 * C::velocity_nodes;
  EXPECT_EQ(at_s.g.template segment<4>(s_row).norm(), 0.0);
  EXPECT_EQ(at_c.g.template segment<4>(c_row).norm(), 0.0);
  EXPECT_EQ(at_s.dg.template middleRows<4>(s_row).norm(), 0.0);
  EXPECT_EQ(at_c.dg.template middleRows<4>(c_row).norm(), 0.0);
}

}  // namespace
}  // namespace pkc
