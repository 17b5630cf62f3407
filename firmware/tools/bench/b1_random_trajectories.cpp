// B1 — 50 random planar4 trajectories, global solution (seed Table II): every method solves one
// horizon spanning the whole trajectory; the executed motions are scored by one integrator at
// h_RT = 1 ms against RMRC.

#include "control/models/planar4.hpp"
#include "control/pkc/executed_motion.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "firmware/tools/bench/b1_methods.hpp"
#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/report.hpp"
#include "firmware/tools/bench/statistics.hpp"
#include "optim/splitmix64.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <sstream>

namespace pkc::bench {

B1Trajectory b1_trajectory(int index)
{
  constexpr auto model = models::planar4();
  SplitMix64 rng(1000 + static_cast<std::uint64_t>(index));
  B1Trajectory tr;
  tr.index = index;
  const double pi = std::numbers::pi;
  tr.q_start(0) = rng.uniform(-pi / 2, pi / 2);
  for (int i = 1; i < 4; ++i) {
    tr.q_start(i) = rng.uniform(-1.2, 1.2);
  }
  FrameKinematics<4> frames;
  forward_kinematics(model, tr.q_start, frames);
  const Eigen::Vector3d w_a = frames.origin[5];
  Eigen::Vector3d w_b;
  for (;;) {
    const double phi = rng.uniform(-pi, pi);
    const double d = rng.uniform(0.3, 0.8);
    w_b = w_a + d * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
    const double r = w_b.head<2>().norm();
    if (r >= 0.25 * 1.30 && r <= 0.9 * 1.30) {
      break;
    }
  }
  tr.duration = std::round(rng.uniform(2.0, 5.0) / 0.1) * 0.1;
  TaskPose start;
  start.position = w_a;
  tr.line = StraightLineTrajectory<2>(start, w_b, tr.duration);
  tr.node_count = static_cast<int>(std::lround(tr.duration / 0.1)) + 1;
  return tr;
}

double b1_executed_cost(const B1Trajectory& tr, const std::vector<Eigen::Vector4d>& u_nodes)
{
  constexpr auto model = models::planar4();
  ExecutedMotion<models::Planar4, IkLevel::velocity, B1Objective> motion(model, b1_objective(), PkcSettings{},
                                                                          tr.q_start, 1e-3);
  const int steps = static_cast<int>(std::lround(tr.duration / 1e-3));
  for (int k = 0; k < steps; ++k) {
    const double t = k * 1e-3;
    Eigen::Vector4d u = Eigen::Vector4d::Zero();
    if (!u_nodes.empty()) {
      const double s = t / 0.1;  // seed eq. (11a)
      const int i = std::min(static_cast<int>(s), static_cast<int>(u_nodes.size()) - 2);
      const double a = s - i;
      u = (1.0 - a) * u_nodes[static_cast<std::size_t>(i)] + a * u_nodes[static_cast<std::size_t>(i + 1)];
    }
    if (!motion.step(tr.line.at(t), u)) {
      return std::numeric_limits<double>::quiet_NaN();
    }
  }
  return motion.cost();
}

namespace {

// Methods whose executed L_impr is within this of the best on a trajectory reached the same optimum.
constexpr double kEqualOptimum = 0.01;

// Each method's solution of `tr`, timed as the median of `repeat` solves, the methods taking
// turns so that a slow phase of the machine does not fall on one method only. A method whose
// repeats disagree is not deterministic and its solution counts as failed.
std::vector<B1Solution> solve_repeatedly(const std::vector<B1Method>& methods, const B1Trajectory& tr, int repeat,
                                         int seed)
{
  std::vector<B1Solution> first(methods.size());
  std::vector<std::vector<double>> seconds(methods.size());
  for (int r = 0; r < repeat; ++r) {
    for (std::size_t m = 0; m < methods.size(); ++m) {
      progress("B1 trajectory " + std::to_string(seed) + " (T = " + format(tr.duration, 1) + " s), solve " +
               std::to_string(r + 1) + "/" + std::to_string(repeat) + ": " + methods[m].name);
      B1Solution sol = methods[m].solve(tr);
      seconds[m].push_back(sol.seconds);
      if (r == 0) {
        first[m] = std::move(sol);
      } else if (sol.ok != first[m].ok || sol.u_nodes != first[m].u_nodes) {
        first[m].ok = false;
      }
    }
  }
  for (std::size_t m = 0; m < methods.size(); ++m) {
    first[m].seconds = median(seconds[m]);
  }
  return first;
}

// The fastest competing method (seconds not NaN) on the latest trajectory (the last entry of
// each L_impr column) among those within kEqualOptimum of the best L_impr there.
std::size_t fastest_at_equal_optimum(const std::vector<std::vector<double>>& improvement,
                                     const std::vector<double>& seconds)
{
  double best_improvement = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; m < seconds.size(); ++m) {
    if (!std::isnan(seconds[m]) && std::isfinite(improvement[m].back())) {
      best_improvement = std::min(best_improvement, improvement[m].back());
    }
  }
  std::size_t fastest = 0;
  double fastest_seconds = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; m < seconds.size(); ++m) {
    const bool equal = std::isfinite(improvement[m].back()) && improvement[m].back() <= best_improvement + kEqualOptimum;
    if (!std::isnan(seconds[m]) && equal && seconds[m] < fastest_seconds) {
      fastest_seconds = seconds[m];
      fastest = m;
    }
  }
  return fastest;
}

}  // namespace

std::string run_b1_random_trajectories(const BenchOptions& options, OutputFiles& files)
{
  const std::vector<B1Method> methods = b1_methods(options);
  struct Row {
    std::vector<double> improvement;
    std::vector<double> t_rel;
    std::vector<double> iterations;
    int wins = 0;
    int wins_at_equal_optimum = 0;
    int failures = 0;
    bool counts_evaluations = false;
  };
  std::vector<Row> rows(methods.size());
  std::vector<double> idx;
  std::vector<double> guess_improvement;  // the ASC guess every method starts from, executed
  std::vector<std::vector<double>> impr_cols(methods.size());
  std::vector<std::vector<double>> trel_cols(methods.size());
  std::vector<std::vector<double>> iteration_cols(methods.size());
  // One untimed solve per method first: each reuses its objects, whose pages are then touched.
  for (const B1Method& method : methods) {
    progress("B1 warm-up: " + method.name);
    method.solve(b1_trajectory(options.b1_seeds.front()));
  }
  for (int seed : options.b1_seeds) {
    const B1Trajectory tr = b1_trajectory(seed);
    const double L_rmrc = b1_executed_cost(tr, {});
    idx.push_back(seed);
    guess_improvement.push_back((b1_executed_cost(tr, b1_asc_guess(tr)) - L_rmrc) / L_rmrc);
    double best_time = 1e300;
    int best = -1;
    std::vector<double> competing_seconds(methods.size(), std::numeric_limits<double>::quiet_NaN());
    const std::vector<B1Solution> solutions = solve_repeatedly(methods, tr, options.repeat, seed);
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const B1Solution& sol = solutions[m];
      const double L = b1_executed_cost(tr, sol.u_nodes);
      const double impr = sol.ok ? (L - L_rmrc) / L_rmrc : std::numeric_limits<double>::quiet_NaN();
      const double t_rel = sol.seconds / tr.duration;
      impr_cols[m].push_back(impr);
      trel_cols[m].push_back(t_rel);
      iteration_cols[m].push_back(sol.iterations);
      rows[m].counts_evaluations = sol.counts_evaluations;
      if (!sol.ok || !std::isfinite(impr)) {
        ++rows[m].failures;
        continue;
      }
      rows[m].improvement.push_back(impr);
      rows[m].t_rel.push_back(t_rel);
      rows[m].iterations.push_back(sol.iterations);
      if (methods[m].competes) {
        competing_seconds[m] = sol.seconds;
        if (sol.seconds < best_time) {
          best_time = sol.seconds;
          best = static_cast<int>(m);
        }
      }
    }
    if (best >= 0) {
      ++rows[static_cast<std::size_t>(best)].wins;
      ++rows[fastest_at_equal_optimum(impr_cols, competing_seconds)].wins_at_equal_optimum;
    }
  }
  progress_done();

  std::ostringstream md;
  md << "### B1 — random planar4 trajectories, global solution (seed Table II)\n\n"
     << options.b1_seeds.size()
     << " trajectories (SplitMix64 seeds 1000 + i), l = 4 l_Jla + 2 l_Cmf + l_u, no hard limits, "
        "h_PKC = 0.1 s (21–51 nodes), executed at h_RT = 1 ms and scored against RMRC. "
        "Seed (MATLAB, i7-9700K): L_impr -23.4 / -23.6 / -23.0 %, T_rel 3.06 / 2.57 / 4.24 "
        "(collocation / shooting / indirect).\n\n";
  MarkdownTable t({"method", "L_impr [%] (mean ± std)", "T_rel [-] (mean ± std)", "T_rel median", "iterations (mean)",
                   "fastest", "fastest at an equal optimum", "failed"});
  const double n = static_cast<double>(options.b1_seeds.size());
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const Summary si = summarize(rows[m].improvement);
    const Summary st = summarize(rows[m].t_rel);
    const Summary it = summarize(rows[m].iterations);
    char trel[64];
    std::snprintf(trel, sizeof trel, "%.2e ± %.1e", st.mean, st.stddev);
    char trel_med[32];
    std::snprintf(trel_med, sizeof trel_med, "%.2e", st.median);
    t.add_row({methods[m].name, format_pm(100 * si.mean, 100 * si.stddev, 1), trel, trel_med, format(it.mean, 1) + (rows[m].counts_evaluations ? " evals" : ""),
               methods[m].competes ? format(100.0 * rows[m].wins / n, 0) + " %" : "(baseline)",
               methods[m].competes ? format(100.0 * rows[m].wins_at_equal_optimum / n, 0) + " %" : "(baseline)",
               std::to_string(rows[m].failures)});
  }
  const Summary sg = summarize(guess_improvement);
  t.add_row({"ASC guess, executed (the start of every method)", format_pm(100 * sg.mean, 100 * sg.stddev, 1), "n/a",
             "n/a", "n/a", "n/a", "n/a", "n/a"});
  md << t.str() << "\n"
     << "Each time is the median of " << options.repeat
     << " solves of the trajectory (the methods taking turns), after one untimed solve per method (every method "
        "reuses its objects, as the firmware does); a method whose repeats return controls that differ in any bit counts as failed. \"Fastest at an "
        "equal optimum\" counts a trajectory for the fastest method among those "
        "whose L_impr is within "
     << format(100.0 * kEqualOptimum, 0)
     << " pp of the best: a method that stops early in a shallower minimum does not win there.\n\n";
  std::vector<std::string> header = {"trajectory", "asc_guess_L_impr"};
  std::vector<std::vector<double>> cols = {idx, guess_improvement};
  for (std::size_t m = 0; m < methods.size(); ++m) {
    header.push_back(methods[m].id + "_L_impr");
    cols.push_back(impr_cols[m]);
    header.push_back(methods[m].id + "_T_rel");
    cols.push_back(trel_cols[m]);
    header.push_back(methods[m].id + (rows[m].counts_evaluations ? "_evaluations" : "_iterations"));
    cols.push_back(iteration_cols[m]);
  }
  files.csv("b1_random_trajectories.csv", header, cols);
  md << "Data: `b1_random_trajectories.csv`.\n\n";
  std::cout << md.str() << std::flush;
  return md.str();
}

}  // namespace pkc::bench
