// B3 — receding-horizon MPC on the Panda, maximising manipulability (shared/spec/benchmarks.md).
// RMRC, ASC (k = 50) and the PKC with both initial guesses are executed at 1 kHz; every PKC cycle
// is also solved by NLopt SLSQP on the very same problem (same horizon data, same initial guess,
// same analytic gradients), so the solve-time comparison is side by side, cycle by cycle.

#include "control/pkc/executed_motion.hpp"
#include "control/pkc/receding_horizon.hpp"
#include "control/scenarios/panda_manipulability.hpp"
#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/elapsed.hpp"
#include "firmware/tools/bench/nlopt_slsqp.hpp"
#include "firmware/tools/bench/report.hpp"
#include "firmware/tools/bench/statistics.hpp"

#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

namespace pkc::bench {
namespace {

constexpr auto panda = models::panda();
namespace b3 = scenarios::panda_manipulability;
using Vec7 = Eigen::Matrix<double, 7, 1>;
using Objective = b3::Objective;
using Controller = b3::Controller;
using Motion = ExecutedMotion<models::Panda, IkLevel::velocity, Objective>;
const Objective kCost = b3::objective();
constexpr double kDuration = b3::duration;
constexpr double kMpcPeriod = 0.1;
constexpr double kAscGain = b3::asc_gain;

struct Trace {
  std::vector<double> t;
  std::vector<double> m;
  std::vector<double> q4;
};

struct LocalRun {
  double m_min = 0.0;
  double t_at_min = 0.0;
  Trace trace;
};

// RMRC (gain 0) or ASC u = k grad l_MM executed at 1 kHz, sampled at t = 0, 1 ms, ..., 6 s.
LocalRun run_local(const StraightLineTrajectory<6>& line, double gain)
{
  Vec7 q(panda.q_comfort.data());
  ChainEvaluation<7, 6> e;
  LocalRun run;
  run.m_min = 1e9;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * 1e-3;
    evaluate_chain(panda, q, {}, gain != 0.0 ? Derivatives::first_order : Derivatives::none, e);
    if (e.pinv.manipulability < run.m_min) {
      run.m_min = e.pinv.manipulability;
      run.t_at_min = t;
    }
    run.trace.t.push_back(t);
    run.trace.m.push_back(e.pinv.manipulability);
    run.trace.q4.push_back(q(3));
    Vec7 u = Vec7::Zero();
    if (gain != 0.0) {
      u = gain * manipulability_gradient(e.pinv, e.dJ);
    }
    q += 1e-3 * velocity_ik(e, line.at(t), u, IkGains{});
  }
  return run;
}

struct PkcRun {
  double m_min = 1e9;
  double t_at_min = 0.0;
  std::vector<double> solve_ms;
  std::vector<double> slsqp_ms;
  std::vector<double> iterations;
  std::vector<double> slsqp_evaluations;
  std::vector<double> objective_gap;  // (f_inhouse - f_slsqp) / |f_slsqp| per cycle, NaN where either failed
  int failed = 0;
  int slsqp_failed = 0;
  Trace trace;
};

template <typename PkcController>
PkcRun run_pkc(const StraightLineTrajectory<6>& line, InitialGuess guess, bool with_slsqp, const std::string& name)
{
  auto controller = std::make_unique<PkcController>(panda, kCost, PkcSettings{}, b3::controller_settings(guess));
  Motion motion(panda, kCost, PkcSettings{}, Vec7(panda.q_comfort.data()), 1e-3);
  PkcRun run;
  auto solve_hook = [&](int cycle, auto&& solve) {
    progress("B3 " + name + ": cycle " + std::to_string(cycle) + "/60");
    const auto t0 = BenchClock::now();
    const PlannerStatus status = solve();
    run.solve_ms.push_back(ms_since(t0));
    run.iterations.push_back(controller->report().iterations);
    if (status != PlannerStatus::done) {
      ++run.failed;
    }
    if (with_slsqp) {
      auto problem = std::make_unique<typename PkcController::Problem>(controller->problem());
      typename PkcController::X x = controller->initial_guess();
      NloptSlsqp<typename PkcController::Problem> slsqp;
      const auto t1 = BenchClock::now();
      const SlsqpResult r = slsqp.solve(*problem, x, 1e-9, 1e-9, 1000);
      run.slsqp_ms.push_back(ms_since(t1));
      run.slsqp_evaluations.push_back(r.evaluations);
      run.slsqp_failed += r.ok ? 0 : 1;
      const double f_in = controller->report().best_feasible_objective;
      run.objective_gap.push_back(r.ok && status == PlannerStatus::done
                                      ? (f_in - r.objective) / std::max(1e-12, std::abs(r.objective))
                                      : std::numeric_limits<double>::quiet_NaN());
    }
    return status;
  };
  // The state at t after the steps before t, as run_local samples it: t = 0 first, then after each step.
  auto sample = [&](const Motion& m) {
    const double mm = m.evaluation().pinv.manipulability;
    if (mm < run.m_min) {
      run.m_min = mm;
      run.t_at_min = m.time();
    }
    run.trace.t.push_back(m.time());
    run.trace.m.push_back(mm);
    run.trace.q4.push_back(m.q()(3));
  };
  sample(motion);
  const auto stats =
      run_receding_horizon(*controller, motion, line, kDuration, 1e-3, static_cast<int>(kMpcPeriod / 1e-3), solve_hook,
                           sample);
  run.failed += 60 - stats.cycles;
  return run;
}

}  // namespace

std::string run_b3_manipulability(const BenchOptions& options, OutputFiles& files)
{
  ChainEvaluation<7, 6> e;
  evaluate_chain(panda, b3::start(), {}, Derivatives::none, e);
  const double m0 = e.pinv.manipulability;
  const StraightLineTrajectory<6> line = b3::trajectory();

  const LocalRun rmrc = run_local(line, 0.0);
  const LocalRun asc = run_local(line, kAscGain);

  // The joint-space variants first (the figures and the SLSQP comparison are theirs), then the
  // same PKC in nullspace coordinates (SLSQP is compared on the joint-space problem only).
  struct Variant {
    std::string name;
    InitialGuess guess;
    bool nullspace_basis;
  };
  const std::vector<Variant> variants = {
      {"PKC (shifted warm start)", InitialGuess::shifted_previous, false},
      {"PKC (ASC initial guess)", InitialGuess::asc, false},
      {"PKC, nullspace coordinates (shifted warm start)", InitialGuess::shifted_previous, true},
      {"PKC, nullspace coordinates (ASC initial guess)", InitialGuess::asc, true}};
  const bool with_slsqp = options.wants("slsqp");
  std::vector<std::vector<PkcRun>> runs;  // per variant, one run per repetition
  for (const auto& v : variants) {
    std::vector<PkcRun>& repeats = runs.emplace_back();
    for (int r = 0; r < options.repeat; ++r) {
      const std::string name = v.name + " run " + std::to_string(r + 1);
      repeats.push_back(v.nullspace_basis ? run_pkc<b3::NullspaceController>(line, v.guess, false, name)
                                          : run_pkc<Controller>(line, v.guess, with_slsqp, name));
    }
  }
  progress_done();

  std::ostringstream md;
  md << "### B3 — receding-horizon PKC on the Panda (manipulability)\n\n";
  md << "Velocity level, T_PKC = 1.5 s, h_PKC = 0.1 s as benchmarks.md words it: 15 nodes, so the last node is "
        "1.4 s ahead (" << Controller::Problem::num_variables
     << " variables, " << Controller::Problem::num_inequality
     << " two-sided limit rows), MPC period "
        "100 ms, l = -l_MM + 0.001 l_u, position and velocity limits, continuity constraint. m0 = "
     << format(m0, 4) << ".\n\n";
  MarkdownTable motion_table({"method", "min manipulability", "% of m0", "at t [s]"});
  motion_table.add_row({"RMRC", format(rmrc.m_min, 4), format(100 * rmrc.m_min / m0, 1), format(rmrc.t_at_min, 2)});
  motion_table.add_row({"ASC (k = 50)", format(asc.m_min, 4), format(100 * asc.m_min / m0, 1), format(asc.t_at_min, 2)});
  // The motion is the same in every repetition (the solver is deterministic): the first one's.
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const PkcRun& first = runs[i].front();
    motion_table.add_row({variants[i].name, format(first.m_min, 4), format(100 * first.m_min / m0, 1),
                          format(first.t_at_min, 2)});
  }
  md << motion_table.str() << "\n";

  // Cycle 0 is the first horizon, planned before the motion starts (cold: identity Hessian, no
  // previous plan) and under no deadline; the MPC cycles proper are 1..60. Both are shown.
  auto over_runs = [](const std::vector<PkcRun>& repeats, std::vector<double> PkcRun::*samples, bool with_plan) {
    std::vector<double> out;
    for (const PkcRun& run : repeats) {
      const std::vector<double>& v = run.*samples;
      out.insert(out.end(), v.begin() + (with_plan || v.empty() ? 0 : 1), v.end());
    }
    return out;
  };
  auto failures = [](const std::vector<PkcRun>& repeats, int PkcRun::*count) {
    int n = 0;
    for (const PkcRun& run : repeats) {
      n += run.*count;
    }
    return n;
  };
  auto p99 = [](const Summary& s, int precision, const std::string& unit) {
    return s.count >= kP99MinSamples ? format(s.p99, precision) + unit : std::string("n/a");
  };
  MarkdownTable timing({"solver", "cycles", "median [ms]", "p99 [ms]", "max [ms]", "max/median", "mean SQP iterations",
                        "deadline (100 ms) met", "failed"});
  auto add_timing_row = [&](const std::string& label, const std::vector<double>& ms, const std::string& iterations,
                            bool under_deadline, int failed) {
    const Summary s = summarize(ms);
    int met = 0;
    for (double t : ms) {
      met += t <= 100.0 ? 1 : 0;
    }
    timing.add_row({label, std::to_string(s.count), format(s.median, 3), p99(s, 3, ""), format(s.max, 3),
                    format(s.max / s.median, 1), iterations,
                    under_deadline ? format(100.0 * met / static_cast<double>(s.count), 1) + " %" : "n/a",
                    std::to_string(failed)});
  };
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const std::vector<PkcRun>& v = runs[i];
    const int failed = failures(v, &PkcRun::failed);
    add_timing_row("in-house SQP, " + variants[i].name + ", MPC cycles", over_runs(v, &PkcRun::solve_ms, false),
                   format(summarize(over_runs(v, &PkcRun::iterations, false)).mean, 2), true, failed);
    add_timing_row("in-house SQP, " + variants[i].name + ", incl. the pre-motion plan",
                   over_runs(v, &PkcRun::solve_ms, true), format(summarize(over_runs(v, &PkcRun::iterations, true)).mean, 2),
                   false, failed);
    if (with_slsqp && !variants[i].nullspace_basis) {
      add_timing_row("NLopt SLSQP, same MPC cycles", over_runs(v, &PkcRun::slsqp_ms, false),
                     format(summarize(over_runs(v, &PkcRun::slsqp_evaluations, false)).mean, 1) + " evals", true,
                     failures(v, &PkcRun::slsqp_failed));
    }
  }
  md << timing.str() << "\n";
  md << "The rows incl. the pre-motion plan add each run's first horizon, which is planned before the motion starts "
        "and has no deadline (deadline n/a: see the MPC cycles row). p99 is the nearest rank, shown from "
     << kP99MinSamples << " samples on (below that it would be the maximum).\n\n";
  if (with_slsqp) {
    MarkdownTable ratio({"initial guess", "median time ratio SLSQP / in-house (per MPC cycle)", "p99 ratio",
                         "median objective gap in-house vs SLSQP (MPC cycles)"});
    for (std::size_t i = 0; i < variants.size(); ++i) {
      if (variants[i].nullspace_basis) {
        continue;
      }
      const std::vector<double> inhouse = over_runs(runs[i], &PkcRun::solve_ms, false);
      const std::vector<double> slsqp = over_runs(runs[i], &PkcRun::slsqp_ms, false);
      std::vector<double> r;
      for (std::size_t c = 0; c < inhouse.size() && c < slsqp.size(); ++c) {
        r.push_back(slsqp[c] / inhouse[c]);
      }
      std::vector<double> gap;
      for (double g : over_runs(runs[i], &PkcRun::objective_gap, false)) {
        if (std::isfinite(g)) {
          gap.push_back(g);
        }
      }
      const Summary rs = summarize(r);
      ratio.add_row({variants[i].name, format(rs.median, 1) + "x", p99(rs, 1, "x"),
                     format(100.0 * summarize(gap).median, 4) + " %"});
    }
    md << ratio.str() << "\n";
  }

  const PkcRun& pkc = runs[0].front();
  files.csv("b3_manipulability.csv", {"t", "m_rmrc", "m_asc", "m_pkc", "q4_rmrc", "q4_asc", "q4_pkc"},
            {rmrc.trace.t, rmrc.trace.m, asc.trace.m, pkc.trace.m, rmrc.trace.q4, asc.trace.q4, pkc.trace.q4});
  // One row per repetition and cycle within it (0: the pre-motion plan); nan where a run has no
  // such solve (SLSQP not run, or a run that stopped early).
  std::vector<std::vector<double>> solve_times(6);
  for (int r = 0; r < options.repeat; ++r) {
    const PkcRun& shifted = runs[0][static_cast<std::size_t>(r)];
    const PkcRun& asc_guess = runs[1][static_cast<std::size_t>(r)];
    const double none = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t c = 0; c < std::max(shifted.solve_ms.size(), asc_guess.solve_ms.size()); ++c) {
      auto at = [&](const std::vector<double>& v) { return c < v.size() ? v[c] : none; };
      const std::array<double, 6> row = {static_cast<double>(r),   static_cast<double>(c), at(shifted.solve_ms),
                                         at(shifted.slsqp_ms),     at(asc_guess.solve_ms), at(asc_guess.slsqp_ms)};
      for (std::size_t k = 0; k < row.size(); ++k) {
        solve_times[k].push_back(row[k]);
      }
    }
  }
  files.csv("b3_solve_times.csv",
            {"repeat", "cycle", "inhouse_shifted_ms", "slsqp_shifted_ms", "inhouse_asc_ms", "slsqp_asc_ms"}, solve_times);
  Plot fig;
  fig.title = "B3: manipulability along the motion (seed Fig. 5e)";
  fig.x_label = "t [s]";
  fig.y_label = "manipulability sqrt(det J J^T)";
  fig.series = {{"RMRC", rmrc.trace.t, rmrc.trace.m}, {"ASC k=50", asc.trace.t, asc.trace.m},
                {"PKC", pkc.trace.t, pkc.trace.m}};
  files.svg("b3_manipulability.svg", fig);
  Plot q4;
  q4.title = "B3: joint 4 (limits shaded)";
  q4.x_label = "t [s]";
  q4.y_label = "q4 [rad]";
  q4.series = {{"RMRC", rmrc.trace.t, rmrc.trace.q4}, {"ASC k=50", asc.trace.t, asc.trace.q4},
               {"PKC", pkc.trace.t, pkc.trace.q4}};
  q4.bands = {{panda.q_max[3], panda.q_max[3] + 0.3}, {panda.q_min[3] - 0.3, panda.q_min[3]}};
  files.svg("b3_joint4.svg", q4);
  // A cycle's time is the median over the repetitions, so one slow run does not draw a spike.
  auto per_cycle_median = [](const std::vector<PkcRun>& repeats, std::vector<double> PkcRun::*samples) {
    PlotSeries series;
    for (std::size_t c = 0;; ++c) {
      std::vector<double> at_cycle;
      for (const PkcRun& run : repeats) {
        if (c < (run.*samples).size()) {
          at_cycle.push_back((run.*samples)[c]);
        }
      }
      if (at_cycle.empty()) {
        return series;
      }
      series.x.push_back(static_cast<double>(c));
      series.y.push_back(summarize(at_cycle).median);
    }
  };
  Plot times;
  times.title = "B3: solve time per MPC cycle (median of " + std::to_string(options.repeat) + " run" +
                (options.repeat == 1 ? "" : "s") + ")";
  times.x_label = "MPC cycle within the run (0: the plan before the motion starts)";
  times.y_label = "solve time [ms] (log)";
  times.log_y = true;
  struct TimeSeries {
    std::string label;
    std::size_t variant;
    std::vector<double> PkcRun::*samples;
  };
  std::vector<TimeSeries> time_series = {{"in-house, shifted", 0, &PkcRun::solve_ms},
                                         {"in-house, ASC guess", 1, &PkcRun::solve_ms}};
  if (with_slsqp) {
    time_series.push_back({"SLSQP, shifted", 0, &PkcRun::slsqp_ms});
    time_series.push_back({"SLSQP, ASC guess", 1, &PkcRun::slsqp_ms});
  }
  for (const TimeSeries& t : time_series) {
    PlotSeries series = per_cycle_median(runs[t.variant], t.samples);
    series.label = t.label;
    times.series.push_back(std::move(series));
  }
  files.svg("b3_solve_times.svg", times);
  md << "Figures: `b3_manipulability.svg`, `b3_joint4.svg`, `b3_solve_times.svg`; data: `b3_manipulability.csv`, "
        "`b3_solve_times.csv`.\n\n";
  std::cout << md.str() << std::flush;
  return md.str();
}

}  // namespace pkc::bench
