// pkc-sqp-bench: solves the HS test set with the in-house SQP and (when built with NLopt) with
// NLopt's SLSQP on the same callbacks, and prints per problem iterations, evaluations, final
// objective, whether the published optimum was reached and the median wall time per solve.
// Usage: pkc-sqp-bench [min_repetitions]

#include "optim/sqp_solver.hpp"
#include "tests/optim/hs_problem_list.hpp"
#include "tests/support/nlp_evaluation.hpp"

#if defined(PKC_HAVE_NLOPT)
#include <nlopt.hpp>
#endif

#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

namespace {

using namespace pkc;
using Clock = std::chrono::steady_clock;

struct Outcome {
  bool ran = false;
  bool reached = false;  // published objective to 1e-6 relative (as the test)
  int iterations = -1;
  int evaluations = 0;
  double objective = 0.0;
  double median_us = 0.0;
  std::string status;
};

double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// Repeats solve() until at least min_reps runs and 20 ms have passed; returns the median.
template <typename F>
double median_time_us(F&& solve, int min_reps)
{
  std::vector<double> t;
  const auto begin = Clock::now();
  while (static_cast<int>(t.size()) < min_reps ||
         (Clock::now() - begin < std::chrono::milliseconds(20) && t.size() < 100000)) {
    const auto a = Clock::now();
    solve();
    t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
  }
  return median(t);
}

template <typename P>
bool reached(double f)
{
  return std::abs(f - P::optimum) <= 1e-6 * std::max(1.0, std::abs(P::optimum));
}

const char* status_name(optim::SolveStatus s)
{
  switch (s) {
    case optim::SolveStatus::converged: return "converged";
    case optim::SolveStatus::iteration_limit: return "iteration_limit";
    case optim::SolveStatus::budget_reached: return "budget_reached";
    case optim::SolveStatus::infeasible: return "infeasible";
    case optim::SolveStatus::qp_iteration_limit: return "qp_iteration_limit";
    case optim::SolveStatus::line_search_failed: return "line_search_failed";
    case optim::SolveStatus::non_finite: return "non_finite";
    case optim::SolveStatus::running: return "running";
    case optim::SolveStatus::not_started: return "not_started";
  }
  return "?";
}

template <typename P>
Outcome run_inhouse(int min_reps)
{
  P problem;
  auto solver = std::make_unique<optim::SqpSolver<P>>(optim::SqpSettings{});
  Outcome o;
  o.ran = true;
  o.median_us = median_time_us([&] { solver->solve(problem, P::start()); }, min_reps);
  o.status = status_name(solver->status());
  o.iterations = solver->report().iterations;
  o.evaluations = solver->report().function_evaluations;
  o.objective = solver->objective();
  o.reached = solver->status() == optim::SolveStatus::converged && reached<P>(o.objective);
  return o;
}

#if defined(PKC_HAVE_NLOPT)
// NLopt calls objective and constraints separately; each callback evaluates the problem (and its
// derivatives when NLopt asks for them), as the in-house solver's callbacks do.
template <typename P>
struct NloptAdapter {
  static constexpr int nx = P::num_variables;
  static constexpr int ne = P::num_equality;
  static constexpr int ni = P::num_inequality;
  P problem;
  int evaluations = 0;
  optim::Vector<nx> x;
  test::NlpEvaluation<P> at;

  void evaluate(const double* xs, bool derivatives)
  {
    for (int i = 0; i < nx; ++i) {
      x(i) = xs[i];
    }
    at.functions(problem, x);
    if (derivatives) {
      at.gradients(problem, x);
    }
  }
  static double objective(unsigned, const double* xs, double* gr, void* data)
  {
    auto* self = static_cast<NloptAdapter*>(data);
    ++self->evaluations;
    self->evaluate(xs, gr != nullptr);
    if (gr != nullptr) {
      for (int i = 0; i < nx; ++i) {
        gr[i] = self->at.grad(i);
      }
    }
    return self->at.f;
  }
  static void equality(unsigned, double* result, unsigned, const double* xs, double* gr, void* data)
  {
    auto* self = static_cast<NloptAdapter*>(data);
    self->evaluate(xs, gr != nullptr);
    for (int r = 0; r < ne; ++r) {
      result[r] = self->at.c(r);
      for (int i = 0; gr != nullptr && i < nx; ++i) {
        gr[r * nx + i] = self->at.dc(r, i);
      }
    }
  }
  static void inequality(unsigned, double* result, unsigned, const double* xs, double* gr, void* data)
  {
    auto* self = static_cast<NloptAdapter*>(data);
    self->evaluate(xs, gr != nullptr);
    for (int r = 0; r < ni; ++r) {
      result[r] = self->at.g(r);
      for (int i = 0; gr != nullptr && i < nx; ++i) {
        gr[r * nx + i] = self->at.dg(r, i);
      }
    }
  }
};

template <typename P>
Outcome run_slsqp(int min_reps)
{
  constexpr int nx = P::num_variables;
  auto adapter = std::make_unique<NloptAdapter<P>>();
  optim::Vector<nx> lower;
  optim::Vector<nx> upper;
  adapter->problem.bounds(lower, upper);
  const optim::Vector<nx> x0 = P::start().cwiseMax(lower).cwiseMin(upper);  // NLopt needs x0 in bounds
  Outcome o;
  o.ran = true;
  std::vector<double> x(nx);
  nlopt::result result = nlopt::FAILURE;
  double f = 0.0;
  o.median_us = median_time_us(
      [&] {
        nlopt::opt opt(nlopt::LD_SLSQP, nx);
        opt.set_lower_bounds(std::vector<double>(lower.data(), lower.data() + nx));
        opt.set_upper_bounds(std::vector<double>(upper.data(), upper.data() + nx));
        opt.set_min_objective(&NloptAdapter<P>::objective, adapter.get());
        if (P::num_equality > 0) {
          opt.add_equality_mconstraint(&NloptAdapter<P>::equality, adapter.get(),
                                       std::vector<double>(P::num_equality, 1e-10));
        }
        if (P::num_inequality > 0) {
          opt.add_inequality_mconstraint(&NloptAdapter<P>::inequality, adapter.get(),
                                         std::vector<double>(P::num_inequality, 1e-10));
        }
        opt.set_xtol_rel(1e-10);
        opt.set_ftol_rel(1e-12);
        opt.set_maxeval(2000);
        x.assign(x0.data(), x0.data() + nx);
        adapter->evaluations = 0;
        try {
          result = opt.optimize(x, f);
        } catch (const std::exception&) {
          result = nlopt::FAILURE;
        }
      },
      min_reps);
  o.status = result > 0 ? "ok" : "failed";
  o.evaluations = adapter->evaluations;
  o.objective = f;
  o.reached = result > 0 && reached<P>(f);
  return o;
}
#endif

struct Row {
  std::string name;
  Outcome inhouse;
  Outcome slsqp;
};

template <typename P>
Row run_problem(int min_reps)
{
  Row row;
  row.name = P::name;
  row.inhouse = run_inhouse<P>(min_reps);
#if defined(PKC_HAVE_NLOPT)
  row.slsqp = run_slsqp<P>(min_reps);
#endif
  return row;
}

template <typename... Ps>
std::vector<Row> run_all(std::tuple<Ps...>*, int min_reps)
{
  return {run_problem<Ps>(min_reps)...};
}

std::string cpu_model()
{
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      return line.substr(line.find(':') + 2);
    }
  }
  return "unknown";
}

}  // namespace

int main(int argc, char** argv)
{
  const int min_reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 21;
  utsname u{};
  uname(&u);
  std::printf("machine: %s %s %s %s, cpu: %s\n", u.nodename, u.sysname, u.release, u.machine, cpu_model().c_str());
  std::printf("median of >= %d solves (and >= 20 ms) per problem and solver; 'ok' = published objective to 1e-6\n",
              min_reps);
  const std::vector<Row> rows = run_all(static_cast<test::hs::AllProblems*>(nullptr), min_reps);

  std::printf("%-16s | %-18s %4s %5s %18s %4s %10s | %5s %18s %4s %10s | %6s\n", "problem", "pkc status", "iter",
              "evals", "objective", "ok", "median us", "evals", "slsqp objective", "ok", "median us", "ratio");
  std::vector<double> ratios;
  int inhouse_ok = 0;
  int slsqp_ok = 0;
  for (const Row& r : rows) {
    inhouse_ok += r.inhouse.reached ? 1 : 0;
    slsqp_ok += r.slsqp.reached ? 1 : 0;
    std::printf("%-16s | %-18s %4d %5d %18.10g %4s %10.2f", r.name.c_str(), r.inhouse.status.c_str(),
                r.inhouse.iterations, r.inhouse.evaluations, r.inhouse.objective, r.inhouse.reached ? "ok" : "--",
                r.inhouse.median_us);
    if (r.slsqp.ran) {
      const double ratio = r.inhouse.median_us / r.slsqp.median_us;
      ratios.push_back(ratio);
      std::printf(" | %5d %18.10g %4s %10.2f | %6.3f\n", r.slsqp.evaluations, r.slsqp.objective,
                  r.slsqp.reached ? "ok" : "--", r.slsqp.median_us, ratio);
    } else {
      std::printf(" | (NLopt not found at configure time)\n");
    }
  }
  std::printf("published optimum reached: pkc %d / %zu", inhouse_ok, rows.size());
  if (!ratios.empty()) {
    std::printf(", slsqp %d / %zu\nmedian time ratio pkc / slsqp over %zu problems: %.3f\n", slsqp_ok, rows.size(),
                ratios.size(), median(ratios));
  } else {
    std::printf("\n");
  }
  return 0;
}
