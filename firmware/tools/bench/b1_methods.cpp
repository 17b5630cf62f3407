#include "firmware/tools/bench/b1_methods.hpp"

#include "control/pkc/shooting_problem.hpp"
#include "firmware/tools/bench/nlopt_slsqp.hpp"
#include "optim/sqp_solver.hpp"

#include <memory>

namespace pkc::bench {
namespace {

constexpr auto planar = models::planar4();
using Shooting = ShootingProblem<models::Planar4, kB1MaxNodes, IkLevel::velocity, kNoLimitRows, false, B1Objective>;

optim::SqpSettings b1_sqp_settings()
{
  optim::SqpSettings s;
  s.max_iterations = 500;
  s.max_evaluations = 5000;
  s.stationarity_tolerance = 1e-6;
  // B1 has no constraints: L-BFGS, since the dense 204 x 204 model cost three quarters of each
  // iteration (docs/benchmarks.md).
  s.limited_memory_history = 8;
  return s;
}

std::vector<Eigen::Vector4d> controls_of(const Shooting& p, const Shooting::X& x, int node_count)
{
  std::vector<Eigen::Vector4d> u;
  for (int k = 0; k < node_count; ++k) {
    u.push_back(p.control(x, k));
  }
  return u;
}

// One problem and one solver per method, allocated once and reused for every trajectory, as the
// firmware allocates its controller once: no solve pays the first touch of their pages.
struct ShootingSolve {
  std::unique_ptr<Shooting> problem = std::make_unique<Shooting>(planar, b1_objective(), PkcSettings{});
  std::unique_ptr<optim::SqpSolver<Shooting>> solver = std::make_unique<optim::SqpSolver<Shooting>>(b1_sqp_settings());
};

B1Solution solve_shooting(ShootingSolve& objects, const B1Trajectory& tr, ObjectiveGradient gradient)
{
  Shooting& p = *objects.problem;
  set_up_global_horizon(p.horizon(), tr);
  p.set_objective_gradient(gradient);
  const auto t0 = BenchClock::now();
  const Shooting::X x0 = stacked_controls<Shooting::X>(b1_asc_guess(tr));
  const optim::SolveStatus status = objects.solver->solve(p, x0);
  B1Solution s;
  s.seconds = seconds_since(t0);
  s.ok = status == optim::SolveStatus::converged || status == optim::SolveStatus::iteration_limit;
  s.iterations = objects.solver->report().iterations;
  s.u_nodes = controls_of(p, objects.solver->x(), tr.node_count);
  return s;
}

B1Solution solve_shooting_slsqp(Shooting& p, const B1Trajectory& tr)
{
  set_up_global_horizon(p.horizon(), tr);
  p.set_objective_gradient(ObjectiveGradient::adjoint);
  const auto t0 = BenchClock::now();
  Shooting::X x = stacked_controls<Shooting::X>(b1_asc_guess(tr));
  NloptSlsqp<Shooting> slsqp;
  const SlsqpResult r = slsqp.solve(p, x, 1e-10, 1e-8, 5000);
  B1Solution s;
  s.seconds = seconds_since(t0);
  s.ok = r.ok;
  s.iterations = r.evaluations;
  s.counts_evaluations = true;
  s.u_nodes = controls_of(p, x, tr.node_count);
  return s;
}

}  // namespace

std::vector<Eigen::Vector4d> b1_asc_guess(const B1Trajectory& tr)
{
  std::vector<Eigen::Vector4d> u;
  Eigen::Vector4d q = tr.q_start;
  ChainEvaluation<4, 2> e;
  const B1Objective objective = b1_objective();
  for (int k = 0; k < tr.node_count; ++k) {
    evaluate_chain(planar, q, {}, Derivatives::first_order, e);
    Eigen::Vector4d gq;
    Eigen::Vector4d gu;
    objective(planar, e, Eigen::Vector4d::Zero(), 0.1 * k, &gq, &gu);
    u.push_back(-gq);
    q += 0.1 * velocity_ik(e, tr.line.at(0.1 * k), u.back(), IkGains{});
  }
  return u;
}

std::vector<B1Method> b1_methods(const BenchOptions& options)
{
  std::vector<B1Method> m;
  if (options.wants("shooting")) {
    auto adjoint = std::make_shared<ShootingSolve>();
    m.push_back({"shooting", "shooting, in-house SQP (adjoint gradient)", true, [adjoint](const B1Trajectory& tr) {
                   return solve_shooting(*adjoint, tr, ObjectiveGradient::adjoint);
                 }});
    auto sensitivities = std::make_shared<ShootingSolve>();
    m.push_back({"shooting_sens", "shooting, in-house SQP (forward sensitivities)", false,
                 [sensitivities](const B1Trajectory& tr) {
                   return solve_shooting(*sensitivities, tr, ObjectiveGradient::forward_sensitivity);
                 }});
  }
  if (options.wants("slsqp")) {
    auto problem = std::make_shared<Shooting>(planar, b1_objective(), PkcSettings{});
    m.push_back({"shooting_slsqp", "shooting, NLopt SLSQP (same gradients)", false,
                 [problem](const B1Trajectory& tr) { return solve_shooting_slsqp(*problem, tr); }});
  }
  append_b1_transcriptions(options, m);
  return m;
}

}  // namespace pkc::bench
