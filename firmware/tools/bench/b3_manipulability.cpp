// B3 — receding-horizon MPC on the Panda, maximising manipulability (shared/spec/benchmarks.md).
// RMRC, ASC (k = 50) and the PKC with both initial guesses are executed at 1 kHz; every PKC cycle
// is also solved by NLopt SLSQP on the very same problem (same horizon data, same initial guess,
// same analytic gradients), so the solve-time comparison is side by side, cycle by cycle.

#include "control/pkc/executed_motion.hpp"
#include "control/pkc/receding_horizon.hpp"
#include "control/scenarios/panda_manipulability.hpp"
#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/nlopt_slsqp.hpp"
#include "firmware/tools/bench/report.hpp"
#include "firmware/tools/bench/statistics.hpp"

#include <chrono>
#include <iostream>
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

double ms_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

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

// RMRC (gain 0) or ASC u = k grad l_MM executed at 1 kHz.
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
  std::vector<double> objective_gap;  // (f_inhouse - f_slsqp) / |f_slsqp| per cycle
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
    const auto t0 = std::chrono::steady_clock::now();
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
      const auto t1 = std::chrono::steady_clock::now();
      const SlsqpResult r = slsqp.solve(*problem, x, 1e-9, 1e-9, 1000);
      run.slsqp_ms.push_back(ms_since(t1));
      run.slsqp_evaluations.push_back(r.evaluations);
      if (!r.ok) {
        ++run.slsqp_failed;
      } else if (status == PlannerStatus::done) {
        const double f_in = controller->report().best_feasible_objective;
        run.objective_gap.push_back((f_in - r.objective) / std::max(1e-12, std::abs(r.objective)));
      }
    }
    return status;
  };
  auto step_hook = [&](const Motion& m) {
    const double mm = m.evaluation().pinv.manipulability;
    if (mm < run.m_min) {
      run.m_min = mm;
      run.t_at_min = m.time();
    }
    run.trace.t.push_back(m.time());
    run.trace.m.push_back(mm);
    run.trace.q4.push_back(m.q()(3));
  };
  const auto stats =
      run_receding_horizon(*controller, motion, line, kDuration, 1e-3, static_cast<int>(kMpcPeriod / 1e-3), solve_hook,
                           step_hook);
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
  std::vector<PkcRun> runs;
  for (const auto& v : variants) {
    PkcRun merged;
    for (int r = 0; r < options.repeat; ++r) {
      const std::string name = v.name + " run " + std::to_string(r + 1);
      PkcRun one = v.nullspace_basis ? run_pkc<b3::NullspaceController>(line, v.guess, false, name)
                                     : run_pkc<Controller>(line, v.guess, with_slsqp, name);
      if (r == 0) {
        merged = one;
      } else {
        merged.solve_ms.insert(merged.solve_ms.end(), one.solve_ms.begin(), one.solve_ms.end());
        merged.slsqp_ms.insert(merged.slsqp_ms.end(), one.slsqp_ms.begin(), one.slsqp_ms.end());
        merged.iterations.insert(merged.iterations.end(), one.iterations.begin(), one.iterations.end());
        merged.slsqp_evaluations.insert(merged.slsqp_evaluations.end(), one.slsqp_evaluations.begin(),
                                        one.slsqp_evaluations.end());
        merged.objective_gap.insert(merged.objective_gap.end(), one.objective_gap.begin(), one.objective_gap.end());
        merged.failed += one.failed;
        merged.slsqp_failed += one.slsqp_failed;
      }
    }
    runs.push_back(std::move(merged));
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
  for (std::size_t i = 0; i < variants.size(); ++i) {
    motion_table.add_row({variants[i].name, format(runs[i].m_min, 4), format(100 * runs[i].m_min / m0, 1),
                          format(runs[i].t_at_min, 2)});
  }
  md << motion_table.str() << "\n";

  // Cycle 0 is the first horizon, planned before the motion starts (cold: identity Hessian, no
  // previous plan) and under no deadline; the MPC cycles proper are 1..60. Both are shown.
  auto during_motion = [&](const std::vector<double>& v, int r) {
    std::vector<double> out;
    const std::size_t per_run = v.size() / static_cast<std::size_t>(std::max(1, r));
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (per_run == 0 || i % per_run != 0) {
        out.push_back(v[i]);
      }
    }
    return out;
  };
  MarkdownTable timing({"solver", "cycles", "median [ms]", "p99 [ms]", "max [ms]", "max/median", "mean SQP iterations",
                        "deadline (100 ms) met", "failed"});
  auto add_timing_row = [&](const std::string& label, const std::vector<double>& ms, const std::string& iterations,
                            int failed) {
    const Summary s = summarize(ms);
    int met = 0;
    for (double t : ms) {
      met += t <= 100.0 ? 1 : 0;
    }
    timing.add_row({label, std::to_string(s.count), format(s.median, 3), format(s.p99, 3), format(s.max, 3),
                    format(s.max / s.median, 1), iterations,
                    format(100.0 * met / static_cast<double>(s.count), 1) + " %", std::to_string(failed)});
  };
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const std::string iters = format(summarize(runs[i].iterations).mean, 2);
    add_timing_row("in-house SQP, " + variants[i].name + ", MPC cycles", during_motion(runs[i].solve_ms, options.repeat),
                   format(summarize(during_motion(runs[i].iterations, options.repeat)).mean, 2), runs[i].failed);
    add_timing_row("in-house SQP, " + variants[i].name + ", incl. the pre-motion plan", runs[i].solve_ms, iters,
                   runs[i].failed);
    if (with_slsqp && !variants[i].nullspace_basis) {
      add_timing_row("NLopt SLSQP, same MPC cycles", during_motion(runs[i].slsqp_ms, options.repeat),
                     format(summarize(during_motion(runs[i].slsqp_evaluations, options.repeat)).mean, 1) + " evals",
                     runs[i].slsqp_failed);
    }
  }
  md << timing.str() << "\n";
  if (with_slsqp) {
    MarkdownTable ratio({"initial guess", "median time ratio SLSQP / in-house (per cycle)", "p99 ratio",
                         "median objective gap in-house vs SLSQP"});
    for (std::size_t i = 0; i < variants.size(); ++i) {
      if (variants[i].nullspace_basis) {
        continue;
      }
      std::vector<double> r;
      for (std::size_t c = 0; c < runs[i].solve_ms.size() && c < runs[i].slsqp_ms.size(); ++c) {
        r.push_back(runs[i].slsqp_ms[c] / runs[i].solve_ms[c]);
      }
      const Summary rs = summarize(r);
      ratio.add_row({variants[i].name, format(rs.median, 1) + "x", format(percentile(r, 99.0), 1) + "x",
                     format(100.0 * percentile(runs[i].objective_gap, 50.0), 4) + " %"});
    }
    md << ratio.str() << "\n";
  }

  files.csv("b3_manipulability.csv", {"t", "m_rmrc", "m_asc", "m_pkc", "q4_rmrc", "q4_asc", "q4_pkc"},
            {rmrc.trace.t, rmrc.trace.m, asc.trace.m, runs[0].trace.m, rmrc.trace.q4, asc.trace.q4, runs[0].trace.q4});
  files.csv("b3_solve_times.csv", {"cycle", "inhouse_shifted_ms", "slsqp_shifted_ms", "inhouse_asc_ms", "slsqp_asc_ms"},
            {[&] {
               std::vector<double> c;
               for (std::size_t i = 0; i < runs[0].solve_ms.size(); ++i) {
                 c.push_back(static_cast<double>(i));
               }
               return c;
             }(),
             runs[0].solve_ms, runs[0].slsqp_ms, runs[1].solve_ms, runs[1].slsqp_ms});
  Plot fig;
  fig.title = "B3: manipulability along the motion (seed Fig. 5e)";
  fig.x_label = "t [s]";
  fig.y_label = "manipulability sqrt(det J J^T)";
  fig.series = {{"RMRC", rmrc.trace.t, rmrc.trace.m}, {"ASC k=50", asc.trace.t, asc.trace.m},
                {"PKC", runs[0].trace.t, runs[0].trace.m}};
  files.svg("b3_manipulability.svg", fig);
  Plot q4;
  q4.title = "B3: joint 4 (limits shaded)";
  q4.x_label = "t [s]";
  q4.y_label = "q4 [rad]";
  q4.series = {{"RMRC", rmrc.trace.t, rmrc.trace.q4}, {"ASC k=50", asc.trace.t, asc.trace.q4},
               {"PKC", runs[0].trace.t, runs[0].trace.q4}};
  q4.bands = {{panda.q_max[3], panda.q_max[3] + 0.3}, {panda.q_min[3] - 0.3, panda.q_min[3]}};
  files.svg("b3_joint4.svg", q4);
  Plot times;
  times.title = "B3: solve time per MPC cycle";
  times.x_label = "cycle";
  times.y_label = "solve time [ms] (log)";
  times.log_y = true;
  std::vector<double> cycles;
  for (std::size_t i = 0; i < runs[0].solve_ms.size(); ++i) {
    cycles.push_back(static_cast<double>(i));
  }
  times.series = {{"in-house, shifted", cycles, runs[0].solve_ms}, {"in-house, ASC guess", cycles, runs[1].solve_ms}};
  if (with_slsqp) {
    times.series.push_back({"SLSQP, shifted", cycles, runs[0].slsqp_ms});
    times.series.push_back({"SLSQP, ASC guess", cycles, runs[1].slsqp_ms});
  }
  files.svg("b3_solve_times.svg", times);
  md << "Figures: `b3_manipulability.svg`, `b3_joint4.svg`, `b3_solve_times.svg`; data: `b3_manipulability.csv`, "
        "`b3_solve_times.csv`.\n\n";
  std::cout << md.str() << std::flush;
  return md.str();
}

}  // namespace pkc::bench
