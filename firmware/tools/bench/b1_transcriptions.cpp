// B1 rows for direct collocation (in-house SQP; trapezoidal defects, and Euler defects as a
// diagnostic) and the indirect gradient method (conjugate gradients with Armijo steps), all
// initialised from the ASC solution like shooting.

#include "control/pkc/collocation_problem.hpp"
#include "control/pkc/indirect_gradient_method.hpp"
#include "firmware/tools/bench/b1_methods.hpp"
#include "optim/sqp_solver.hpp"

#include <memory>

namespace pkc::bench {
namespace {

constexpr auto planar = models::planar4();
using Collocation =
    CollocationProblem<models::Planar4, kB1MaxNodes, IkLevel::velocity, kNoLimitRows, false, B1Objective>;
using Indirect = IndirectGradientMethod<models::Planar4, kB1MaxNodes, IkLevel::velocity, B1Objective>;

optim::SqpSettings collocation_sqp_settings()
{
  optim::SqpSettings s;
  s.max_iterations = 500;
  s.max_evaluations = 5000;
  s.stationarity_tolerance = 1e-6;
  s.feasibility_tolerance = 1e-9;
  return s;
}

optim::ConjugateGradientSettings indirect_settings()
{
  optim::ConjugateGradientSettings s;
  s.max_iterations = 2000;
  s.max_evaluations = 20000;
  s.gradient_tolerance = 1e-6;  // absolute, as the SQP's stationarity test for shooting
  s.relative_decrease_tolerance = 1e-10;
  return s;
}

// One problem, solver and start per method, allocated once and reused for every trajectory, as
// the firmware allocates its controller once: no solve pays the first touch of their pages.
struct CollocationSolve {
  std::unique_ptr<Collocation> problem = std::make_unique<Collocation>(planar, b1_objective(), PkcSettings{});
  std::unique_ptr<optim::SqpSolver<Collocation>> solver =
      std::make_unique<optim::SqpSolver<Collocation>>(collocation_sqp_settings());
  std::unique_ptr<Collocation::X> x0 = std::make_unique<Collocation::X>();
};

B1Solution solve_collocation(CollocationSolve& objects, const B1Trajectory& tr, double defect_theta)
{
  Collocation& p = *objects.problem;
  set_up_global_horizon(p.horizon(), tr);
  const auto t0 = BenchClock::now();
  const bool guessed = p.initial_guess_from(stacked_controls<Collocation::Controls>(b1_asc_guess(tr)), *objects.x0);
  p.set_defect_theta(defect_theta);
  const optim::SolveStatus status = guessed ? objects.solver->solve(p, *objects.x0) : optim::SolveStatus::non_finite;
  B1Solution sol;
  sol.seconds = seconds_since(t0);
  sol.ok = status == optim::SolveStatus::converged || status == optim::SolveStatus::iteration_limit;
  sol.iterations = objects.solver->report().iterations;
  for (int k = 0; k < tr.node_count; ++k) {
    sol.u_nodes.push_back(p.control(objects.solver->x(), k));
  }
  return sol;
}

B1Solution solve_indirect(Indirect& method, const B1Trajectory& tr)
{
  set_up_global_horizon(method.horizon(), tr);
  const auto t0 = BenchClock::now();
  const optim::SolveStatus status = method.solve(stacked_controls<Indirect::U>(b1_asc_guess(tr)));
  B1Solution sol;
  sol.seconds = seconds_since(t0);
  // line_search_failed here means the Armijo test reached the round-off floor of the cost; the
  // iterate is the last accepted one and consistent.
  sol.ok = status == optim::SolveStatus::converged || status == optim::SolveStatus::iteration_limit ||
           status == optim::SolveStatus::line_search_failed;
  sol.iterations = method.report().iterations;
  for (int k = 0; k < tr.node_count; ++k) {
    sol.u_nodes.push_back(method.control(method.u(), k));
  }
  return sol;
}

}  // namespace

void append_b1_transcriptions(const BenchOptions& options, std::vector<B1Method>& methods)
{
  if (options.wants("collocation")) {
    auto trapezoidal = std::make_shared<CollocationSolve>();
    methods.push_back({"collocation", "collocation, in-house SQP", true,
                       [trapezoidal](const B1Trajectory& tr) { return solve_collocation(*trapezoidal, tr, 0.5); }});
    // The shooting NLP in collocation form: Euler defects, which the ASC guess satisfies. It
    // tells the full-space SQP's path from the trapezoidal rule as the reason for other minima.
    auto euler = std::make_shared<CollocationSolve>();
    methods.push_back({"collocation_euler", "collocation, Euler defects (diagnostic)", false,
                       [euler](const B1Trajectory& tr) { return solve_collocation(*euler, tr, 0.0); }});
  }
  if (options.wants("indirect")) {
    auto method = std::make_shared<Indirect>(planar, b1_objective(), PkcSettings{}, indirect_settings());
    methods.push_back({"indirect", "indirect gradient method (CG + Armijo)", true,
                       [method](const B1Trajectory& tr) { return solve_indirect(*method, tr); }});
  }
}

}  // namespace pkc::bench
