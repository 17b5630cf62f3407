// Direct collocation: analytic objective gradient, defect and limit Jacobians against central
// differences on both IK levels, both robots, with and without the continuity constraint and
// with idle nodes, for the trapezoidal rule and other theta; the Euler initialisation and its
// relation to shooting; no heap.

#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/collocation_problem.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "optim/splitmix64.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/control/pkc/test_horizon.hpp"
#include "tests/support/combined_evaluation_check.hpp"
#include "tests/support/gradient_check.hpp"
#include "tests/control/random_configuration.hpp"

#include <gtest/gtest.h>

#include <array>
#include <memory>

namespace pkc {
namespace {

constexpr auto planar = models::planar4();
constexpr auto panda = models::panda();
constexpr LimitRows kAllLimits{true, true, true};

using PlanarObjective = WeightedObjective<4, 2, 4>;
using PandaObjective = WeightedObjective<7, 6, 6>;
const PlanarObjective kPlanarCost{{4.0, 2.0, 1.0, -0.5, 0.3}};
const PandaObjective kPandaCost{{0.0, 0.0, 0.001, -1.0, 0.3}};

template <typename Problem>
void set_up_horizon(Problem& p, const auto& model, const Eigen::Vector3d& goal, double T, int node_count)
{
  test::set_up_horizon(p.horizon(), model, goal, T, node_count);
}
// Random controls, the states of their rollout, then every state perturbed so that the defects
// are not zero (the derivatives must hold off the dynamics too).
template <typename Problem>
typename Problem::X random_point(Problem& p, std::uint64_t seed)
{
  SplitMix64 rng(seed);
  typename Problem::Controls u = test::random_vector<Problem::num_controls>(rng, 0.5);
  typename Problem::X x;
  EXPECT_TRUE(p.initial_guess_from(u, x));
  for (int i = Problem::num_controls; i < Problem::num_variables; ++i) {
    x(i) += rng.uniform(-0.05, 0.05);
  }
  return x;
}

// Rows of each kind, every kind checked against its own scale: the defects of q (and of qd on
// acceleration level), and the velocity and acceleration limit rows.
template <typename Problem>
constexpr std::array<int, 2> defect_kind_rows()
{
  constexpr int per_state = Problem::num_equality / Problem::state_blocks;
  return {per_state, Problem::state_blocks == 2 ? per_state : 0};
}
template <typename Problem>
constexpr std::array<int, 2> limit_kind_rows()
{
  return {Problem::N * Problem::velocity_nodes, Problem::N * Problem::acceleration_nodes};
}

template <typename Problem>
void check_derivatives(Problem& p, std::uint64_t seed)
{
  using X = typename Problem::X;
  constexpr int nx = Problem::num_variables;
  constexpr int ne = Problem::num_equality;
  constexpr int ni = Problem::num_inequality;
  const X x = random_point(p, seed);
  double f = 0.0;
  auto c = std::make_unique<optim::Vector<ne>>();
  auto g = std::make_unique<optim::Vector<ni>>();
  auto dc = std::make_unique<optim::Matrix<ne, nx>>();
  auto dg = std::make_unique<optim::Matrix<ni, nx>>();
  X grad;
  ASSERT_TRUE(p.evaluate_functions(x, f, *c, *g));
  ASSERT_TRUE(p.evaluate_gradients(x, grad, *dc, *dg));
  test::expect_one_pass_equals_two(p, x);

  // Tolerances of the issue; central differences with step 1e-6 carry O(1e-12 f''') truncation
  // and O(1e-10) round-off, far below them. Floor 1e-3: the scale below which entries count as 0.
  const X numeric_grad = test::central_difference_gradient<nx>(
      [&](const X& xs) {
        double fs = 0.0;
        p.evaluate_functions(xs, fs, *c, *g);
        return fs;
      },
      x);
  EXPECT_LT(test::relative_error(grad, numeric_grad, 1e-3), 1e-6);

  auto numeric_dc = std::make_unique<optim::Matrix<ne, nx>>();
  *numeric_dc = test::central_difference_jacobian<ne, nx>(
      [&](const X& xs, optim::Vector<ne>& out) {
        double fs = 0.0;
        p.evaluate_functions(xs, fs, out, *g);
      },
      x);
  EXPECT_LT(test::relative_error_per_block(*dc, *numeric_dc, defect_kind_rows<Problem>(), 1e-3), 1e-5);

  if constexpr (ni > 0) {
    auto numeric_dg = std::make_unique<optim::Matrix<ni, nx>>();
    *numeric_dg = test::central_difference_jacobian<ni, nx>(
        [&](const X& xs, optim::Vector<ni>& out) {
          double fs = 0.0;
          p.evaluate_functions(xs, fs, *c, out);
        },
        x);
    EXPECT_LT(test::relative_error_per_block(*dg, *numeric_dg, limit_kind_rows<Problem>(), 1e-3), 1e-5);
  }
}

TEST(CollocationProblem, VelocityLevelDerivativesMatchCentralDifferencesPlanar)
{
  using P = CollocationProblem<models::Planar4, 8, IkLevel::velocity, kAllLimits, false, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  check_derivatives(*p, 11);
}

TEST(CollocationProblem, VelocityLevelDerivativesWithContinuityAndIdleNodesPlanar)
{
  using P = CollocationProblem<models::Planar4, 10, IkLevel::velocity, kAllLimits, true, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 7);
  check_derivatives(*p, 12);
}

TEST(CollocationProblem, AccelerationLevelDerivativesMatchCentralDifferencesPlanar)
{
  using P = CollocationProblem<models::Planar4, 8, IkLevel::acceleration, kAllLimits, false, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  check_derivatives(*p, 13);
}

TEST(CollocationProblem, AccelerationLevelDerivativesWithContinuityAndIdleNodesPlanar)
{
  using P = CollocationProblem<models::Planar4, 9, IkLevel::acceleration, kAllLimits, true, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 6);
  check_derivatives(*p, 14);
}

TEST(CollocationProblem, ThetaRuleDerivativesMatchCentralDifferencesOnBothLevels)
{
  using V = CollocationProblem<models::Planar4, 10, IkLevel::velocity, kAllLimits, true, PlanarObjective>;
  auto v = std::make_unique<V>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*v, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 7);
  v->set_defect_theta(0.0);
  check_derivatives(*v, 19);
  using A = CollocationProblem<models::Planar4, 9, IkLevel::acceleration, kAllLimits, true, PlanarObjective>;
  auto a = std::make_unique<A>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*a, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 6);
  a->set_defect_theta(0.25);
  check_derivatives(*a, 20);
}

TEST(CollocationProblem, VelocityLevelDerivativesMatchCentralDifferencesPanda)
{
  using P = CollocationProblem<models::Panda, 6, IkLevel::velocity, kAllLimits, true, PandaObjective>;
  auto p = std::make_unique<P>(panda, kPandaCost, PkcSettings{});
  set_up_horizon(*p, panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 6);
  check_derivatives(*p, 15);
}

TEST(CollocationProblem, VelocityLevelDerivativesWithoutContinuityPanda)
{
  using P = CollocationProblem<models::Panda, 5, IkLevel::velocity, kAllLimits, false, PandaObjective>;
  auto p = std::make_unique<P>(panda, kPandaCost, PkcSettings{});
  set_up_horizon(*p, panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 5);
  check_derivatives(*p, 16);
}

TEST(CollocationProblem, AccelerationLevelDerivativesMatchCentralDifferencesPanda)
{
  using P = CollocationProblem<models::Panda, 5, IkLevel::acceleration, kAllLimits, false, PandaObjective>;
  auto p = std::make_unique<P>(panda, kPandaCost, PkcSettings{});
  set_up_horizon(*p, panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 5);
  check_derivatives(*p, 17);
}

TEST(CollocationProblem, AccelerationLevelDerivativesWithContinuityPanda)
{
  using P = CollocationProblem<models::Panda, 5, IkLevel::acceleration, kAllLimits, true, PandaObjective>;
  auto p = std::make_unique<P>(panda, kPandaCost, PkcSettings{});
  set_up_horizon(*p, panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 4);
  check_derivatives(*p, 18);
}

TEST(CollocationProblem, PositionAndAccelerationLevelVelocityLimitsAreBounds)
{
  using P = CollocationProblem<models::Planar4, 5, IkLevel::acceleration, kAllLimits, true, PlanarObjective>;
  static_assert(P::num_variables == 4 * 4 + 2 * 4 * 4);
  static_assert(P::num_equality == 2 * 4 * 4);
  static_assert(P::num_inequality == 4 * 4);  // two-sided acceleration rows at nodes 1..4 only
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  P::X lower;
  P::X upper;
  p->bounds(lower, upper);
  EXPECT_TRUE(std::isinf(lower(0)) && std::isinf(upper(P::num_controls - 1)));
  EXPECT_EQ(lower(P::q_offset), planar.q_min[0]);
  EXPECT_EQ(upper(P::q_offset + 3), planar.q_max[3]);
  EXPECT_EQ(lower(P::qd_offset + 1), -planar.qd_max[1]);
  EXPECT_EQ(upper(P::num_variables - 1), planar.qd_max[3]);
}

// For Euler states q_{k+1} = q_k + h f_k the trapezoidal defect (7) is exactly h/2 (f_{k+1} - f_k),
// and the Euler defect zero.
TEST(CollocationProblem, DefectsOfTheEulerInitialisationAreHalfTheVelocityChangeAndNoneForEuler)
{
  using P = CollocationProblem<models::Planar4, 12, IkLevel::velocity, kNoLimitRows, false, PlanarObjective>;
  auto p = std::make_unique<P>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*p, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 9);
  SplitMix64 rng(7);
  P::Controls u = test::random_vector<P::num_controls>(rng, 0.5);
  P::X x;
  ASSERT_TRUE(p->initial_guess_from(u, x));
  double f = 0.0;
  optim::Vector<P::num_equality> c;
  optim::Vector<0> g;
  ASSERT_TRUE(p->evaluate_functions(x, f, c, g));
  const double h = p->horizon().h;
  for (int k = 0; k + 1 < 9; ++k) {
    const Eigen::Vector4d expected = 0.5 * h * (p->f_ik(k + 1) - p->f_ik(k));
    EXPECT_LT((c.segment<4>(4 * k) - expected).lpNorm<Eigen::Infinity>(), 1e-14) << "node " << k;
  }
  // Idle intervals hold the last active state: their defects vanish.
  EXPECT_EQ(c.tail<4 * 3>().lpNorm<Eigen::Infinity>(), 0.0);
  EXPECT_TRUE((p->q(x, 11).array() == p->q(x, 8).array()).all());
  // theta = 0 turns eq. (7) into forward Euler, the rule of the shooting rollout (eq. 12): the
  // same states satisfy those defects.
  p->set_defect_theta(0.0);
  ASSERT_TRUE(p->evaluate_functions(x, f, c, g));
  EXPECT_LT(c.lpNorm<Eigen::Infinity>(), 1e-15);
}

TEST(CollocationProblem, CostAtTheShootingRolloutIsTheShootingCost)
{
  constexpr int K = 10;
  using C = CollocationProblem<models::Planar4, K, IkLevel::velocity, kNoLimitRows, true, PlanarObjective>;
  using S = ShootingProblem<models::Planar4, K, IkLevel::velocity, kNoLimitRows, true, PlanarObjective>;
  auto col = std::make_unique<C>(planar, kPlanarCost, PkcSettings{});
  auto sho = std::make_unique<S>(planar, kPlanarCost, PkcSettings{});
  set_up_horizon(*col, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  set_up_horizon(*sho, planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  SplitMix64 rng(8);
  S::X u = test::random_vector<S::num_variables>(rng, 0.5);
  C::X x;
  ASSERT_TRUE(col->initial_guess_from(u, x));
  double f_col = 0.0;
  double f_sho = 0.0;
  optim::Vector<C::num_equality> c;
  optim::Vector<0> none;
  ASSERT_TRUE(col->evaluate_functions(x, f_col, c, none));
  ASSERT_TRUE(sho->evaluate_functions(u, f_sho, none, none));
  // Same states (the same Euler arithmetic), same controls, same quadrature.
  EXPECT_NEAR(f_col, f_sho, 1e-13 * std::abs(f_sho));
  for (int k = 0; k < 8; ++k) {
    EXPECT_TRUE((col->q(x, k) - sho->q(k)).lpNorm<Eigen::Infinity>() < 1e-14) << "node " << k;
    EXPECT_TRUE((col->control(x, k) - sho->control(u, k)).lpNorm<Eigen::Infinity>() == 0.0);
  }
}

// Problems and their outputs live in static storage, as on the target.
using PandaMpc =
    CollocationProblem<models::Panda, 15, IkLevel::velocity, LimitRows{true, true, false}, true, PandaObjective>;
PandaMpc g_panda_mpc(panda, kPandaCost, PkcSettings{});
optim::Vector<PandaMpc::num_equality> g_c;
optim::Vector<PandaMpc::num_inequality> g_g;
optim::Matrix<PandaMpc::num_equality, PandaMpc::num_variables> g_dc;
optim::Matrix<PandaMpc::num_inequality, PandaMpc::num_variables> g_dg;

TEST(CollocationProblem, EvaluationAllocatesNothing)
{
  set_up_horizon(g_panda_mpc, panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 15);
  const PandaMpc::X x = random_point(g_panda_mpc, 19);
  PandaMpc::X grad;
  double f = 0.0;
  const test::NoHeapScope scope;
  const bool ok = g_panda_mpc.evaluate_functions(x, f, g_c, g_g) && g_panda_mpc.evaluate_gradients(x, grad, g_dc, g_dg);
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(ok);
}

}  // namespace
}  // namespace pkc
