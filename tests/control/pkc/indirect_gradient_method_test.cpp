// The indirect gradient method: its costate gradient against central differences of the
// discretised cost and against the shooting adjoint; one iteration allocates nothing; and, end to
// end on a small B1-like global problem, shooting, collocation and the indirect method agree.

#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/collocation_problem.hpp"
#include "control/pkc/executed_motion.hpp"
#include "control/pkc/indirect_gradient_method.hpp"
#include "control/pkc/nullspace_plan.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "optim/splitmix64.hpp"
#include "tests/control/pkc/test_horizon.hpp"
#include "optim/sqp_solver.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/gradient_check.hpp"
#include "tests/control/random_configuration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

namespace pkc {
namespace {

constexpr auto planar = models::planar4();
constexpr auto panda = models::panda();

using PlanarObjective = WeightedObjective<4, 2, 4>;
using PandaObjective = WeightedObjective<7, 6, 6>;
const PlanarObjective kPlanarCost{{4.0, 2.0, 1.0, -0.5, 0.3}};
const PandaObjective kPandaCost{{0.0, 0.0, 0.001, -1.0, 0.3}};
const PlanarObjective kB1Cost{{4.0, 2.0, 1.0, 0.0, 0.3}};  // benchmarks.md B1: 4 l_Jla + 2 l_Cmf + l_u


template <typename Method>
void check_gradient(Method& method, std::uint64_t seed)
{
  using U = typename Method::U;
  constexpr int n = Method::num_variables;
  SplitMix64 rng(seed);
  U u = test::random_vector<n>(rng, 0.5);
  double L = 0.0;
  U grad;
  ASSERT_TRUE(method.gradient_at(u, L, grad));
  const U numeric = test::central_difference_gradient<n>(
      [&](const U& us) {
        double Ls = 0.0;
        method.cost_at(us, Ls);
        return Ls;
      },
      u);
  // The objective-gradient tolerance; floor 1e-3 as in the shooting checks.
  EXPECT_LT(test::relative_error(grad, numeric, 1e-3), 1e-6);
  // Idle nodes do not influence the cost.
  const int active = method.horizon().node_count;
  const int idle_variables = Method::num_variables - active * Method::N;
  EXPECT_EQ(grad.tail(idle_variables).template lpNorm<Eigen::Infinity>(), 0.0);
}

TEST(IndirectGradientMethod, CostateGradientMatchesCentralDifferencesPlanar)
{
  using Method = IndirectGradientMethod<models::Planar4, 12, IkLevel::velocity, PlanarObjective>;
  auto m = std::make_unique<Method>(planar, kPlanarCost, PkcSettings{}, optim::ConjugateGradientSettings{});
  test::set_up_horizon(m->horizon(), planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 9);
  check_gradient(*m, 21);
}

TEST(IndirectGradientMethod, CostateGradientMatchesCentralDifferencesPanda)
{
  using Method = IndirectGradientMethod<models::Panda, 6, IkLevel::velocity, PandaObjective>;
  auto m = std::make_unique<Method>(panda, kPandaCost, PkcSettings{}, optim::ConjugateGradientSettings{});
  test::set_up_horizon(m->horizon(), panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 6);
  check_gradient(*m, 22);
}

// The same discretised cost and the same Euler recursion: the costate sweep is the shooting
// adjoint (up to the order of floating-point operations).
TEST(IndirectGradientMethod, AccelerationLevelCostateGradientMatchesCentralDifferences)
{
  using PlanarMethod = IndirectGradientMethod<models::Planar4, 10, IkLevel::acceleration, PlanarObjective>;
  auto m = std::make_unique<PlanarMethod>(planar, kPlanarCost, PkcSettings{}, optim::ConjugateGradientSettings{});
  test::set_up_horizon(m->horizon(), planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 8);
  m->horizon().qd_initial = Eigen::Vector4d::Constant(0.05);
  check_gradient(*m, 21);
  using PandaMethod = IndirectGradientMethod<models::Panda, 5, IkLevel::acceleration, PandaObjective>;
  auto p = std::make_unique<PandaMethod>(panda, kPandaCost, PkcSettings{}, optim::ConjugateGradientSettings{});
  test::set_up_horizon(p->horizon(), panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 5);
  check_gradient(*p, 22);
}

TEST(IndirectGradientMethod, AccelerationLevelGradientEqualsTheShootingSensitivities)
{
  constexpr int K = 9;
  using Method = IndirectGradientMethod<models::Planar4, K, IkLevel::acceleration, PlanarObjective>;
  using Shooting = ShootingProblem<models::Planar4, K, IkLevel::acceleration, kNoLimitRows, false, PlanarObjective>;
  auto m = std::make_unique<Method>(planar, kPlanarCost, PkcSettings{}, optim::ConjugateGradientSettings{});
  auto s = std::make_unique<Shooting>(planar, kPlanarCost, PkcSettings{});
  test::set_up_horizon(m->horizon(), planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, K);
  test::set_up_horizon(s->horizon(), planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, K);
  SplitMix64 rng(23);
  Method::U u = test::random_vector<Method::num_variables>(rng, 0.5);
  double L = 0.0;
  Method::U g_costate;
  ASSERT_TRUE(m->gradient_at(u, L, g_costate));
  double f = 0.0;
  optim::Vector<0> c;
  optim::Vector<0> gi;
  optim::Matrix<0, Shooting::num_variables> dc;
  optim::Matrix<0, Shooting::num_variables> dg;
  Shooting::X g_sensitivity;
  ASSERT_TRUE(s->evaluate_functions(u, f, c, gi));
  ASSERT_TRUE(s->evaluate_gradients(u, g_sensitivity, dc, dg));
  EXPECT_NEAR(L, f, 1e-12 * std::abs(f));
  EXPECT_LT((g_costate - g_sensitivity).lpNorm<Eigen::Infinity>(), 1e-11 * std::max(1.0, g_sensitivity.norm()));
}

TEST(IndirectGradientMethod, CostateGradientEqualsTheShootingAdjoint)
{
  constexpr int K = 10;
  using Method = IndirectGradientMethod<models::Planar4, K, IkLevel::velocity, PlanarObjective>;
  using S = ShootingProblem<models::Planar4, K, IkLevel::velocity, kNoLimitRows, false, PlanarObjective>;
  auto m = std::make_unique<Method>(planar, kPlanarCost, PkcSettings{}, optim::ConjugateGradientSettings{});
  auto s = std::make_unique<S>(planar, kPlanarCost, PkcSettings{});
  test::set_up_horizon(m->horizon(), planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, K);
  test::set_up_horizon(s->horizon(), planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, K);
  s->set_objective_gradient(ObjectiveGradient::adjoint);
  SplitMix64 rng(23);
  Method::U u = test::random_vector<Method::num_variables>(rng, 0.5);
  double L = 0.0;
  double f = 0.0;
  Method::U grad;
  S::X grad_shooting;
  optim::Vector<0> none;
  optim::Matrix<0, S::num_variables> no_rows;
  ASSERT_TRUE(m->gradient_at(u, L, grad));
  ASSERT_TRUE(s->evaluate_functions(u, f, none, none));
  ASSERT_TRUE(s->evaluate_gradients(u, grad_shooting, no_rows, no_rows));
  EXPECT_NEAR(L, f, 1e-14 * std::abs(f));
  EXPECT_LT((grad - grad_shooting).lpNorm<Eigen::Infinity>(), 1e-13 * grad.lpNorm<Eigen::Infinity>());
}

using PandaIndirect = IndirectGradientMethod<models::Panda, 15, IkLevel::velocity, PandaObjective>;
PandaIndirect g_panda_indirect(panda, kPandaCost, PkcSettings{}, optim::ConjugateGradientSettings{});

TEST(IndirectGradientMethod, AnIterationAllocatesNothing)
{
  test::set_up_horizon(g_panda_indirect.horizon(), panda, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0, 15);
  g_panda_indirect.start(PandaIndirect::U::Zero());
  ASSERT_EQ(g_panda_indirect.status(), optim::SolveStatus::running);
  const test::NoHeapScope scope;
  g_panda_indirect.step(1);
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_EQ(g_panda_indirect.report().iterations, 1);
}

TEST(IndirectGradientMethod, StopsAtTheIterationLimit)
{
  using Method = IndirectGradientMethod<models::Planar4, 12, IkLevel::velocity, PlanarObjective>;
  optim::ConjugateGradientSettings cg;
  cg.max_iterations = 2;
  auto m = std::make_unique<Method>(planar, kB1Cost, PkcSettings{}, cg);
  test::set_up_horizon(m->horizon(), planar, Eigen::Vector3d(0.5, 0.6, 0.0), 2.0, 12);
  double L0 = 0.0;
  ASSERT_TRUE(m->cost_at(Method::U::Zero(), L0));
  EXPECT_EQ(m->solve(Method::U::Zero()), optim::SolveStatus::iteration_limit);
  EXPECT_EQ(m->report().iterations, 2);
  EXPECT_LT(m->cost(), L0);
}

// ---- End to end: a B1-like global problem (benchmarks.md B1, trajectory seed 1000, T = 2 s).

constexpr int kNodes = 21;  // T = 2 s at h_PKC = 0.1 s
using Shooting = ShootingProblem<models::Planar4, kNodes, IkLevel::velocity, kNoLimitRows, false, PlanarObjective>;
using Collocation =
    CollocationProblem<models::Planar4, kNodes, IkLevel::velocity, kNoLimitRows, false, PlanarObjective>;
using Indirect = IndirectGradientMethod<models::Planar4, kNodes, IkLevel::velocity, PlanarObjective>;
using Plan = NullspacePlan<4, kNodes>;

struct B1Case {
  Eigen::Vector4d q_start;
  StraightLineTrajectory<2> trajectory;
};

// benchmarks.md B1: q_start, then w_b drawn until 0.25 * 1.30 <= |w_b| <= 0.9 * 1.30.
B1Case b1_case(std::uint64_t seed, double T)
{
  SplitMix64 rng(seed);
  B1Case b;
  b.q_start(0) = rng.uniform(-std::numbers::pi / 2.0, std::numbers::pi / 2.0);
  for (int i = 1; i < 4; ++i) {
    b.q_start(i) = rng.uniform(-1.2, 1.2);
  }
  ChainEvaluation<4, 2> e;
  evaluate_chain(planar, b.q_start, PseudoInverseSettings{}, Derivatives::none, e);
  Eigen::Vector3d w_b;
  do {
    const double phi = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double d = rng.uniform(0.3, 0.8);
    w_b = e.pose.position + d * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
  } while (w_b.head<2>().norm() < 0.25 * 1.30 || w_b.head<2>().norm() > 0.9 * 1.30);
  b.trajectory = StraightLineTrajectory<2>(e.pose, w_b, T);
  return b;
}

template <typename Horizon>
void global_horizon(Horizon& hz, const B1Case& b)
{
  hz.node_count = kNodes;
  hz.h = 0.1;
  hz.t0 = 0.0;
  hz.q_initial = b.q_start;
  hz.sample(b.trajectory);
}

// Cost L of the executed motion (benchmarks.md): the plan interpolated (eq. 11a), h_RT = 1 ms.
double executed_cost(const B1Case& b, const Plan& plan)
{
  ExecutedMotion<models::Planar4, IkLevel::velocity, PlanarObjective> motion(planar, kB1Cost, PkcSettings{},
                                                                          b.q_start, 1e-3);
  const int steps = static_cast<int>(std::lround(b.trajectory.duration() / 1e-3));
  for (int i = 0; i < steps; ++i) {
    const std::int64_t t_ns = static_cast<std::int64_t>(i) * 1'000'000;
    if (!motion.step(b.trajectory.at(1e-9 * static_cast<double>(t_ns)), interpolate(plan, t_ns))) {
      return std::numeric_limits<double>::infinity();
    }
  }
  return motion.cost();
}

template <typename ControlAt>
Plan plan_of(ControlAt&& control_at)
{
  Plan plan;
  plan.node_count = kNodes;
  for (int k = 0; k < kNodes; ++k) {
    plan.u[static_cast<std::size_t>(k)] = control_at(k);
  }
  return plan;
}

optim::SqpSettings converged_sqp()
{
  optim::SqpSettings s;
  s.max_iterations = 500;
  s.max_evaluations = 20000;
  s.stationarity_tolerance = 1e-8;
  s.feasibility_tolerance = 1e-10;
  return s;
}

Shooting g_shooting(planar, kB1Cost, PkcSettings{});
Collocation g_collocation(planar, kB1Cost, PkcSettings{});
Indirect g_indirect(planar, kB1Cost, PkcSettings{}, [] {
  optim::ConjugateGradientSettings s;
  s.max_iterations = 2000;
  s.max_evaluations = 50000;
  s.gradient_tolerance = 1e-7;
  s.relative_decrease_tolerance = 0.0;
  return s;
}());
optim::SqpSolver<Shooting> g_shooting_sqp(converged_sqp());
optim::SqpSolver<Collocation> g_collocation_sqp(converged_sqp());

TEST(Transcriptions, ShootingCollocationAndIndirectAgreeOnAGlobalB1Problem)
{
  const B1Case b = b1_case(1000, 2.0);
  global_horizon(g_shooting.horizon(), b);
  global_horizon(g_collocation.horizon(), b);
  global_horizon(g_indirect.horizon(), b);
  const Shooting::X u_rmrc = Shooting::X::Zero();

  // Shooting and the indirect method minimise the same function of u (trapezoidal cost over
  // the Euler trajectory) from the same start.
  const optim::SolveStatus s_shooting = g_shooting_sqp.solve(g_shooting, u_rmrc);
  EXPECT_EQ(s_shooting, optim::SolveStatus::converged);
  const optim::SolveStatus s_indirect = g_indirect.solve(u_rmrc);
  EXPECT_TRUE(s_indirect == optim::SolveStatus::converged) << static_cast<int>(s_indirect);
  const double L_shooting = g_shooting_sqp.objective();
  const double L_indirect = g_indirect.cost();
  // Near a strict minimiser f - f* ~ |g|^2 / (2 lambda_min) and |u - u*| ~ |g| / lambda_min. With
  // lambda_min of the order of the control penalty's curvature, h w_u / 2 = 0.05, and |g| <= 1e-7
  // (CG; the SQP stops at 1e-8 relative), that is ~1e-13 and ~2e-6: 1e-9 relative and 1e-5.
  const double u_difference = (g_indirect.u() - g_shooting_sqp.x()).lpNorm<Eigen::Infinity>();
  std::printf("shooting vs indirect: |L difference| %.2e, |u difference|_inf %.2e\n", std::abs(L_indirect - L_shooting),
              u_difference);
  EXPECT_NEAR(L_indirect, L_shooting, 1e-9 * std::abs(L_shooting));
  EXPECT_LT(u_difference, 1e-5);

  // Collocation discretises the dynamics by the trapezoid, not Euler, so its optimum differs
  // by O(h); compare it with its own converged optimum and, loosely, on the executed motion.
  Collocation::X x0;
  ASSERT_TRUE(g_collocation.initial_guess_from(u_rmrc, x0));
  const optim::SolveStatus s_collocation = g_collocation_sqp.solve(g_collocation, x0);
  EXPECT_EQ(s_collocation, optim::SolveStatus::converged);
  EXPECT_LT(g_collocation_sqp.report().feasibility, 1e-9);

  const Collocation::X& x_col = g_collocation_sqp.x();
  const double L_rmrc = executed_cost(b, plan_of([](int) { return Eigen::Vector4d::Zero().eval(); }));
  const Shooting::X& u_shooting = g_shooting_sqp.x();
  const Indirect::U& u_indirect = g_indirect.u();
  const double L_exec_shooting = executed_cost(b, plan_of([&](int k) { return g_shooting.control(u_shooting, k); }));
  const double L_exec_indirect = executed_cost(b, plan_of([&](int k) { return g_indirect.control(u_indirect, k); }));
  const double L_exec_collocation = executed_cost(b, plan_of([&](int k) { return g_collocation.control(x_col, k); }));
  const double impr_shooting = (L_exec_shooting - L_rmrc) / L_rmrc;
  const double impr_indirect = (L_exec_indirect - L_rmrc) / L_rmrc;
  const double impr_collocation = (L_exec_collocation - L_rmrc) / L_rmrc;
  std::printf("L_RMRC %.6f  L_impr shooting %.4f %%, indirect %.4f %%, collocation %.4f %% "
              "(own optima: shooting %.8f, indirect %.8f, collocation %.8f)\n",
              L_rmrc, 100.0 * impr_shooting, 100.0 * impr_indirect, 100.0 * impr_collocation, L_shooting, L_indirect,
              g_collocation_sqp.objective());
  EXPECT_LT(impr_shooting, -0.01);  // the PKC improves on RMRC at all
  EXPECT_NEAR(impr_indirect, impr_shooting, 1e-6);
  // The B1 target: the methods agree on L_impr within 1 percentage point.
  EXPECT_NEAR(impr_collocation, impr_shooting, 0.01);
}

}  // namespace
}  // namespace pkc
