// B2 — planar4-obstacle, global mode: analytic gradients against forward differences (seed
// Table I), for shooting and collocation, with a fixed budget of 5 SQP iterations (as in the seed)
// and to convergence. Same problem, same start, same solver; only the derivatives differ.

#include "control/pkc/collocation_problem.hpp"
#include "control/pkc/executed_motion.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/elapsed.hpp"
#include "firmware/tools/bench/obstacle_scenario.hpp"
#include "firmware/tools/bench/report.hpp"
#include "firmware/tools/bench/statistics.hpp"
#include "optim/forward_difference_problem.hpp"
#include "optim/sqp_solver.hpp"

#include <array>
#include <iostream>
#include <memory>
#include <sstream>

namespace pkc::bench {
namespace {

constexpr auto planar = models::planar4();
constexpr int kNodes = 39;
constexpr LimitRows kAllLimits{true, true, true};
using Shooting = ShootingProblem<models::Planar4, kNodes, IkLevel::velocity, kAllLimits, false, ObstacleObjective>;
using Collocation = CollocationProblem<models::Planar4, kNodes, IkLevel::velocity, kAllLimits, false, ObstacleObjective>;

struct Outcome {
  double seconds = 0.0;
  double evaluation_seconds = 0.0;  // of seconds, the time inside the problem's evaluations
  double objective = 0.0;
  int iterations = 0;
  std::vector<Eigen::Vector4d> u;
};

optim::SqpSettings settings(int iterations)
{
  optim::SqpSettings s;
  s.max_iterations = iterations;
  s.max_evaluations = 100000;
  s.stationarity_tolerance = 1e-6;
  s.complementarity_tolerance = 1e-6;
  s.feasibility_tolerance = 1e-8;
  return s;
}

template <typename Problem>
void set_up(Problem& p, const ObstacleScenario& sc)
{
  auto& hz = p.horizon();
  hz.node_count = kNodes;
  hz.h = 0.1;
  hz.t0 = 0.0;
  hz.q_initial = sc.q0;
  hz.sample(sc.line);
}

// The ASC initial guess of the seed: u = -grad l_CA along an Euler rollout.
std::vector<Eigen::Vector4d> asc_guess(const ObstacleScenario& sc, const ObstacleObjective& objective)
{
  std::vector<Eigen::Vector4d> u;
  Eigen::Vector4d q = sc.q0;
  ChainEvaluation<4, 2> e;
  for (int k = 0; k < kNodes; ++k) {
    evaluate_chain(planar, q, {}, Derivatives::first_order, e);
    Eigen::Vector4d gq;
    Eigen::Vector4d gu;
    objective(planar, e, Eigen::Vector4d::Zero(), 0.1 * k, &gq, &gu);
    u.push_back(-gq);
    q += 0.1 * velocity_ik(e, sc.line.at(0.1 * k), u.back(), IkGains{});
  }
  return u;
}

// The problem as the solver sees it, with the wall time inside its evaluations summed. The rest of
// a solve is the solver's own work (QP, model update, line search), the same for analytic and
// forward-difference derivatives, so the ratio of the evaluation times is what the whole-solve
// ratio would be if that work were free.
template <typename P>
class TimedEvaluations {
public:
  static constexpr int num_variables = P::num_variables;
  static constexpr int num_equality = P::num_equality;
  static constexpr int num_inequality = P::num_inequality;
  using X = optim::Vector<num_variables>;
  using Ce = optim::Vector<num_equality>;
  using Ci = optim::Vector<num_inequality>;
  using Dc = optim::Matrix<num_equality, num_variables>;
  using Dg = optim::Matrix<num_inequality, num_variables>;

  explicit TimedEvaluations(P& problem) : problem_(problem) {}

  void bounds(X& lower, X& upper) const { problem_.bounds(lower, upper); }
  void inequality_bounds(Ci& lower, Ci& upper) const
    requires optim::HasInequalityBounds<P>
  {
    problem_.inequality_bounds(lower, upper);
  }
  bool evaluate_functions(const X& x, double& f, Ce& c, Ci& g)
  {
    return timed([&] { return problem_.evaluate_functions(x, f, c, g); });
  }
  bool evaluate_gradients(const X& x, X& grad, Dc& dc, Dg& dg)
  {
    return timed([&] { return problem_.evaluate_gradients(x, grad, dc, dg); });
  }
  bool evaluate_functions_and_gradients(const X& x, double& f, Ce& c, Ci& g, X& grad, Dc& dc, Dg& dg)
    requires optim::HasCombinedEvaluation<P>
  {
    return timed([&] { return problem_.evaluate_functions_and_gradients(x, f, c, g, grad, dc, dg); });
  }

  double seconds() const { return seconds_; }

private:
  template <typename Work>
  bool timed(const Work& work)
  {
    const auto t0 = BenchClock::now();
    const bool ok = work();
    seconds_ += seconds_since(t0);
    return ok;
  }

  P& problem_;
  double seconds_ = 0.0;
};

// One solve from x0, timed `repeat` times from scratch; seconds and evaluation_seconds are medians
// (the solves are deterministic, so every repetition returns the same iterate). One solver object
// serves every repetition (solve() restarts it cold), after one untimed solve: a solver allocated
// per repetition paid the first touch of its megabyte of pages inside the timing, 2-3 ms here
// when B2 ran alone (5x instead of 17x), while the firmware's solver is allocated once and locked.
template <typename Problem, typename Wrapped>
Outcome solve(Problem& problem, Wrapped& solved_problem, const typename Problem::X& x0, int iterations, int repeat)
{
  std::vector<double> seconds;
  std::vector<double> evaluation_seconds;
  Outcome o;
  auto solver = std::make_unique<optim::SqpSolver<TimedEvaluations<Wrapped>>>(settings(iterations));
  TimedEvaluations<Wrapped> warm_up(solved_problem);
  solver->solve(warm_up, x0);
  for (int r = 0; r < repeat; ++r) {
    TimedEvaluations<Wrapped> timed(solved_problem);
    const auto t0 = BenchClock::now();
    solver->solve(timed, x0);
    seconds.push_back(seconds_since(t0));
    evaluation_seconds.push_back(timed.seconds());
    o.objective = solver->objective();
    o.iterations = solver->report().iterations;
    o.u.clear();
    for (int k = 0; k < kNodes; ++k) {
      o.u.push_back(problem.control(solver->x(), k));
    }
  }
  o.seconds = summarize(seconds).median;
  o.evaluation_seconds = summarize(evaluation_seconds).median;
  return o;
}

template <typename Problem>
std::pair<Outcome, Outcome> analytic_and_fd(const ObstacleScenario& sc, const typename Problem::X& x0, int iterations,
                                            int repeat)
{
  const ObstacleObjective objective = sc.objective(1.0);
  auto analytic = std::make_unique<Problem>(planar, objective, PkcSettings{});
  set_up(*analytic, sc);
  const Outcome a = solve(*analytic, *analytic, x0, iterations, repeat);
  auto inner = std::make_unique<Problem>(planar, objective, PkcSettings{});
  set_up(*inner, sc);
  auto fd = std::make_unique<optim::ForwardDifferenceProblem<Problem>>(*inner);
  const Outcome f = solve(*inner, *fd, x0, iterations, repeat);
  return {a, f};
}

struct DerivativeCost {
  double analytic_us = 0.0;            // evaluate_functions_and_gradients, analytic (one pass)
  double analytic_two_pass_us = 0.0;   // evaluate_functions, then evaluate_gradients, analytic
  double forward_difference_us = 0.0;  // the same by forward differences
  double functions_us = 0.0;           // evaluate_functions alone (t_f)
  double jacobian_write_us = 0.0;      // one pass over the dense Jacobians (W)
};

// Median wall times at x of one function + gradient evaluation (the pure cost of the derivatives,
// without the QP): analytic in one pass, as the SQP evaluates at its start and the NLopt baseline
// whenever it wants gradients, and in the two passes the SQP's merit line search makes; and by
// forward differences. Also the two parts every method pays: one function evaluation and one
// pass over the dense Jacobians the NLP interface returns. Forward differences cost
// (n + 1) t_f + W, so no analytic method can be faster than that by more than
// ((n + 1) t_f + W) / (t_f + W).
template <typename Problem>
DerivativeCost gradient_evaluation_us(const ObstacleScenario& sc, const typename Problem::X& x)
{
  auto problem = std::make_unique<Problem>(planar, sc.objective(1.0), PkcSettings{});
  set_up(*problem, sc);
  auto fd = std::make_unique<optim::ForwardDifferenceProblem<Problem>>(*problem);
  typename Problem::X grad;
  auto c = std::make_unique<optim::Vector<Problem::num_equality>>();
  auto g = std::make_unique<optim::Vector<Problem::num_inequality>>();
  auto dc = std::make_unique<optim::Matrix<Problem::num_equality, Problem::num_variables>>();
  auto dg = std::make_unique<optim::Matrix<Problem::num_inequality, Problem::num_variables>>();
  double f = 0.0;
  // Timed in rounds, each with one forward-difference evaluation and ten of everything else, so
  // that all variants see the same phases of a shared machine and their ratios compare like
  // with like.
  constexpr int rounds = 21;
  constexpr int per_round = 10;
  std::vector<double> analytic;
  std::vector<double> two_pass;
  std::vector<double> forward;
  std::vector<double> functions;
  std::vector<double> write;
  const auto time_us = [](std::vector<double>& samples, int repetitions, const auto& work) {
    for (int r = 0; r < repetitions; ++r) {
      const auto t0 = BenchClock::now();
      work();
      samples.push_back(us_since(t0));
    }
  };
  const auto derivatives = [&](auto& p) {
    p.evaluate_functions(x, f, *c, *g);
    p.evaluate_gradients(x, grad, *dc, *dg);
  };
  for (int round = 0; round < rounds; ++round) {
    time_us(analytic, per_round,
            [&] { problem->evaluate_functions_and_gradients(x, f, *c, *g, grad, *dc, *dg); });
    time_us(two_pass, per_round, [&] { derivatives(*problem); });
    time_us(forward, 1, [&] { derivatives(*fd); });
    time_us(functions, per_round, [&] { problem->evaluate_functions(x, f, *c, *g); });
    time_us(write, per_round, [&] {
      dc->setZero();
      dg->setZero();
    });
  }
  DerivativeCost cost;
  cost.analytic_us = summarize(analytic).median;
  cost.analytic_two_pass_us = summarize(two_pass).median;
  cost.forward_difference_us = summarize(forward).median;
  cost.functions_us = summarize(functions).median;
  cost.jacobian_write_us = summarize(write).median;
  return cost;
}

struct MotionFacts {
  double cost = 0.0;
  double min_distance = 0.0;
};

MotionFacts execute(const ObstacleScenario& sc, const std::vector<Eigen::Vector4d>& u_nodes)
{
  ExecutedMotion<models::Planar4, IkLevel::velocity, ObstacleObjective> motion(planar, sc.objective(1.0), PkcSettings{},
                                                                                 sc.q0, 1e-3);
  MotionFacts facts;
  facts.min_distance = sc.min_distance(sc.q0);
  for (int k = 0; k < 3800; ++k) {
    const double t = k * 1e-3;
    Eigen::Vector4d u = Eigen::Vector4d::Zero();
    if (!u_nodes.empty()) {
      const double s = t / 0.1;
      const int i = std::min(static_cast<int>(s), kNodes - 2);
      u = u_nodes[static_cast<std::size_t>(i)] + (s - i) * (u_nodes[static_cast<std::size_t>(i + 1)] - u_nodes[static_cast<std::size_t>(i)]);
    }
    if (!motion.step(sc.line.at(t), u)) {
      break;  // cost() is NaN: the table shows the failed execution
    }
    facts.min_distance = std::min(facts.min_distance, sc.min_distance(motion.q()));
  }
  facts.cost = motion.cost();
  return facts;
}

}  // namespace

std::string run_b2_obstacle_gradients(const BenchOptions& options, OutputFiles& files)
{
  const ObstacleScenario sc;
  const ObstacleObjective objective = sc.objective(1.0);
  const auto guess = asc_guess(sc, objective);
  Shooting::X xs = Shooting::X::Zero();
  for (int k = 0; k < kNodes; ++k) {
    xs.segment<4>(4 * k) = guess[static_cast<std::size_t>(k)];
  }
  auto colloc_for_guess = std::make_unique<Collocation>(planar, objective, PkcSettings{});
  set_up(*colloc_for_guess, sc);
  auto xc = std::make_unique<Collocation::X>();
  colloc_for_guess->initial_guess_from(xs, *xc);

  struct Row {
    std::string method;
    std::string budget;
    int iteration_limit;  // 5, or 500 for "to convergence"
    Outcome analytic;
    Outcome fd;
  };
  std::vector<Row> rows;
  for (const int iterations : {5, 500}) {
    const std::string budget = iterations == 5 ? "5 iterations" : "to convergence";
    if (options.wants("shooting")) {
      progress("B2 shooting, " + budget);
      auto [a, f] = analytic_and_fd<Shooting>(sc, xs, iterations, options.repeat);
      rows.push_back({"shooting", budget, iterations, a, f});
    }
    if (options.wants("collocation")) {
      progress("B2 collocation, " + budget);
      auto [a, f] = analytic_and_fd<Collocation>(sc, *xc, iterations, options.repeat);
      rows.push_back({"collocation", budget, iterations, a, f});
    }
  }
  progress_done();
  const DerivativeCost shoot = gradient_evaluation_us<Shooting>(sc, xs);
  const DerivativeCost coll = gradient_evaluation_us<Collocation>(sc, *xc);
  const MotionFacts rmrc = execute(sc, {});
  std::ostringstream md;
  md << "### B2 — planar4-obstacle, analytic vs forward-difference gradients (seed Table I)\n\n"
        "Global mode, 39 nodes, l = 20 l_CA + l_u, position, velocity and acceleration limits, in-house SQP, "
        "ASC initial guess. Seed (MATLAB): shooting 10.96 s vs 691.01 s (63x), collocation 20.57 s vs 1366.20 s "
        "(66x), 5 iterations. Solve times are medians of "
     << options.repeat
     << " solves from scratch. Of each, the time inside the problem's evaluations is timed apart: the rest is the "
        "solver's own work (QP, BFGS update, line search), which both variants share, so the ratio of the "
        "evaluation times is what the whole solve would reach if that work were free.\n\n";
  MarkdownTable t({"method", "budget", "analytic [s]", "forward diff. [s]", "ratio",
                   "of which in evaluations [s] (a / fd)", "ratio of the evaluations", "iterations (a / fd)",
                   "objective (a / fd)", "executed min distance [m] (a)"});
  std::vector<std::string> csv_methods;
  std::vector<std::vector<double>> csv(11);
  for (const auto& r : rows) {
    const MotionFacts m = execute(sc, r.analytic.u);
    csv_methods.push_back(r.method);
    const std::array<double, 11> values = {static_cast<double>(r.iteration_limit),
                                           r.analytic.seconds,
                                           r.fd.seconds,
                                           r.fd.seconds / r.analytic.seconds,
                                           r.analytic.evaluation_seconds,
                                           r.fd.evaluation_seconds,
                                           static_cast<double>(r.analytic.iterations),
                                           static_cast<double>(r.fd.iterations),
                                           r.analytic.objective,
                                           r.fd.objective,
                                           m.min_distance};
    for (std::size_t c = 0; c < values.size(); ++c) {
      csv[c].push_back(values[c]);
    }
    char obj[96];
    std::snprintf(obj, sizeof obj, "%.5g / %.5g", r.analytic.objective, r.fd.objective);
    t.add_row({r.method, r.budget, format(r.analytic.seconds, 4), format(r.fd.seconds, 4),
               format(r.fd.seconds / r.analytic.seconds, 1) + "x",
               format(r.analytic.evaluation_seconds, 4) + " / " + format(r.fd.evaluation_seconds, 4),
               format(r.fd.evaluation_seconds / r.analytic.evaluation_seconds, 1) + "x",
               std::to_string(r.analytic.iterations) + " / " + std::to_string(r.fd.iterations), obj,
               format(m.min_distance, 3)});
  }
  md << t.str() << "\n";
  files.csv("b2_obstacle_gradients.csv",
            {"method", "iteration_limit", "analytic_s", "forward_difference_s", "ratio", "analytic_evaluations_s",
             "forward_difference_evaluations_s", "iterations_analytic",
             "iterations_forward_difference", "objective_analytic", "objective_forward_difference",
             "executed_min_distance_m"},
            csv, csv_methods);
  MarkdownTable ge({"method", "one function + gradient evaluation, analytic, one pass [us]", "forward differences [us]",
                   "ratio", "analytic, two passes [us]", "ratio (two passes)", "function evaluation t_f [us]",
                   "dense Jacobian pass W [us]", "bound ((n+1) t_f + W) / (t_f + W)"});
  const auto add = [&](const std::string& name, const DerivativeCost& d, int n) {
    const double bound = ((n + 1) * d.functions_us + d.jacobian_write_us) / (d.functions_us + d.jacobian_write_us);
    ge.add_row({name, format(d.analytic_us, 1), format(d.forward_difference_us, 1),
                format(d.forward_difference_us / d.analytic_us, 1) + "x", format(d.analytic_two_pass_us, 1),
                format(d.forward_difference_us / d.analytic_two_pass_us, 1) + "x", format(d.functions_us, 1),
                format(d.jacobian_write_us, 1), format(bound, 1) + "x"});
  };
  add("shooting (" + std::to_string(Shooting::num_variables) + " variables, " +
          std::to_string(Shooting::num_inequality) + " two-sided limit rows)",
      shoot, Shooting::num_variables);
  add("collocation (" + std::to_string(Collocation::num_variables) + " variables, " +
          std::to_string(Collocation::num_equality) + " defects, " + std::to_string(Collocation::num_inequality) +
          " limit rows)",
      coll, Collocation::num_variables);
  md << "Cost of the derivatives alone (medians of 21 alternating rounds, at the initial guess; the seed's time was dominated by "
        "derivative evaluations, ours by the QP, so the whole-solve ratio above is smaller). Every method pays one "
        "function evaluation t_f and one pass W over the dense constraint Jacobians of the NLP interface; forward "
        "differences cost (n + 1) t_f + W, which bounds the ratio any analytic gradient can reach. One pass: the "
        "rollout with derivatives also yields the functions (evaluate_functions_and_gradients); two passes: "
        "evaluate_functions, then evaluate_gradients at the same point, as after each accepted step of the "
        "merit line search:\n\n"
     << ge.str() << "\nRMRC on the same scenario: minimum link-obstacle distance " << format(rmrc.min_distance, 3)
     << " m (scenarios.md: -0.120 m). Data: `b2_obstacle_gradients.csv`.\n\n";
  std::cout << md.str() << std::flush;
  return md.str();
}

}  // namespace pkc::bench
