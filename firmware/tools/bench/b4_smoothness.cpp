// B4 — smoothness of the executed motion (seed Fig. 4): PKC in MPC mode (T_PKC = 1 s) on the
// planar4-obstacle scenario. Two comparisons:
//
// 1. The variants of benchmarks.md at their weights (velocity level, "damped velocity",
//    acceleration level), with RMRC beside them. At w_u = 1 in l = 20 l_CA + w_u l_u neither
//    level leaves RMRC's motion, so this table alone says nothing about smoothness.
// 2. A sweep of w_u for both levels, to compare them at equal obstacle clearance as Fig. 4 does.
//    The same w_u does not buy the same clearance on both levels: on acceleration level u is a
//    nullspace acceleration held against the damping k qd of seed eq. (2), so a nullspace velocity v
//    needs u = k v and costs about k^2 = 25 times more l_u than on velocity level.
//
// "Damped velocity": the seed gives l = 20 l_CA + 0.1 l_u and calls the 0.1 l_u "additional
// damping"; benchmarks.md adds "the seed's damping term", which the seed does not spell out. Our
// reading is the joint-acceleration limit rows of (3d). Whether they ever bind is measured (rows at
// their bound at every solution, and the same run without them), and the table note says so.

#include "control/pkc/executed_motion.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/pkc/receding_horizon.hpp"
#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/obstacle_scenario.hpp"
#include "firmware/tools/bench/report.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

namespace pkc::bench {
namespace {

constexpr auto planar = models::planar4();
constexpr int kNodes = 11;            // T_PKC = 1 s
constexpr double kServoPeriod = 1e-3;  // h_RT
constexpr int kStepsPerCycle = 100;    // MPC period 100 ms
constexpr LimitRows kVelocityRowLimits{true, true, false};  // benchmarks.md's velocity row
constexpr LimitRows kAllLimits{true, true, true};           // (3d)
// A row counts as active within this distance of its bound: far above the SQP's feasibility
// tolerance (1e-8), far below any margin that would leave the row slack by choice.
constexpr double kActiveRowTolerance = 1e-6;
const std::vector<double> kSweepWeights = {1.0, 0.3, 0.1, 0.03, 0.01, 0.003, 0.001};

struct Run {
  std::string name;
  IkLevel level = IkLevel::velocity;
  double control_weight = 1.0;  // w_u
  double max_qdd = 0.0;
  double rms_jerk = 0.0;
  double min_distance = 0.0;
  double collision_cost = 0.0;  // L_CA = integral of l_CA over the executed motion
  double control_cost = 0.0;    // L_u = integral of l_u
  double spec_cost = 0.0;       // L = 20 L_CA + L_u, benchmarks.md's weights, whatever w_u the run used
  int solves = 0;               // horizons, the pre-motion plan included
  int failed = 0;               // of them, solves whose plan was not taken (the previous one kept running)
  bool completed = false;       // the motion ran to T (a singular configuration stops it early)
  double end_time = 0.0;
  bool has_acceleration_rows = false;
  int solves_at_acceleration_limit = 0;  // solutions with a joint-acceleration row at its bound
  double peak_planned_qdd = 0.0;         // largest abs of an acceleration row over the solutions
  std::vector<double> t;
  std::vector<double> l_ca;
  std::vector<double> qd4;
  std::vector<Eigen::Vector4d> q;
};

// Scores an executed motion sample by sample at h_RT: qdd and jerk by differences of the
// executed joint velocity, the smallest link-obstacle distance, and l_CA for its integral.
class Scorer {
public:
  Scorer(const ObstacleScenario& sc, Run& run) : sc_(sc), run_(run)
  {
    collision_only_ = sc.objective(0.0);
    collision_only_.collision_weight = 1.0;
  }

  template <typename Motion>
  void sample(const Motion& m)
  {
    const double l_ca = collision_only_(planar, m.evaluation(), Eigen::Vector4d::Zero(), m.time(), nullptr, nullptr);
    if (!run_.t.empty()) {
      const Eigen::Vector4d qdd = (m.qd() - qd_prev_) / kServoPeriod;
      if (steps_ > 0) {
        jerk_sq_ += ((qdd - qdd_prev_) / kServoPeriod).squaredNorm();
      }
      run_.max_qdd = std::max(run_.max_qdd, qdd.cwiseAbs().maxCoeff());
      run_.collision_cost += 0.5 * kServoPeriod * (run_.l_ca.back() + l_ca);  // ExecutedMotion::cost's trapezoid
      qdd_prev_ = qdd;
      ++steps_;
    }
    qd_prev_ = m.qd();
    run_.min_distance = std::min(run_.min_distance, sc_.min_distance(m.q()));
    run_.t.push_back(m.time());
    run_.l_ca.push_back(l_ca);
    run_.qd4.push_back(m.qd()(3));
    run_.q.push_back(m.q());
  }

  // The motion's own L is 20 L_CA + w_u L_u. l_CA does not depend on u, so L_u is what remains of
  // it after the collision part, which sample() integrates with the same trapezoid.
  template <typename Motion>
  void finish(const Motion& m, double collision_weight)
  {
    run_.end_time = m.time();
    run_.completed = steps_ == static_cast<int>(std::lround(sc_.duration / kServoPeriod));
    run_.rms_jerk = steps_ > 1 ? std::sqrt(jerk_sq_ / (steps_ - 1)) : 0.0;
    run_.control_cost = run_.control_weight > 0.0
                            ? (m.cost() - collision_weight * run_.collision_cost) / run_.control_weight
                            : 0.0;
    run_.spec_cost = collision_weight * run_.collision_cost + run_.control_cost;
  }

private:
  const ObstacleScenario& sc_;
  Run& run_;
  ObstacleObjective collision_only_;
  Eigen::Vector4d qd_prev_ = Eigen::Vector4d::Zero();
  Eigen::Vector4d qdd_prev_ = Eigen::Vector4d::Zero();
  double jerk_sq_ = 0.0;
  int steps_ = 0;
};

// RMRC has no control to weigh (u = 0): its L is 20 L_CA.
template <IkLevel Level>
Run rmrc(const ObstacleScenario& sc, const std::string& name)
{
  const ObstacleObjective objective = sc.objective(0.0);
  using Motion = ExecutedMotion<models::Planar4, Level, ObstacleObjective>;
  Motion motion(planar, objective, PkcSettings{}, sc.q0, kServoPeriod);
  Run r;
  r.name = name;
  r.level = Level;
  r.control_weight = 0.0;
  r.min_distance = std::numeric_limits<double>::infinity();
  Scorer scorer(sc, r);
  scorer.sample(motion);
  const int steps = static_cast<int>(std::lround(sc.duration / kServoPeriod));
  for (int i = 0; i < steps && motion.step(sc.line.at(i * kServoPeriod), Eigen::Vector4d::Zero()); ++i) {
    scorer.sample(motion);
  }
  scorer.finish(motion, objective.collision_weight);
  return r;
}

// The joint-acceleration rows of the plan just published, evaluated on a problem of the same
// horizon: how many sit at their bound, and their largest magnitude.
template <typename Problem, typename Plan>
void record_acceleration_rows(Problem& probe, const Problem& solved, const Plan& plan, Run& r)
{
  probe.horizon() = solved.horizon();
  typename Problem::X x;
  for (int k = 1; k < Plan::max_nodes; ++k) {
    x.template segment<Problem::N>((k - 1) * Problem::N) = plan.u[static_cast<std::size_t>(k)];
  }
  double f = 0.0;
  optim::Vector<0> c;
  optim::Vector<Problem::num_inequality> g;
  optim::Vector<Problem::num_inequality> lower;
  optim::Vector<Problem::num_inequality> upper;
  if (!probe.evaluate_functions(x, f, c, g)) {
    return;
  }
  probe.inequality_bounds(lower, upper);
  constexpr int first = Problem::N * (Problem::position_nodes + Problem::velocity_nodes);
  constexpr int count = Problem::N * Problem::acceleration_nodes;
  bool at_limit = false;
  for (int i = first; i < first + count; ++i) {
    if (std::isfinite(upper(i))) {
      r.peak_planned_qdd = std::max(r.peak_planned_qdd, std::abs(g(i)));
      at_limit = at_limit || g(i) >= upper(i) - kActiveRowTolerance || g(i) <= lower(i) + kActiveRowTolerance;
    }
  }
  r.solves_at_acceleration_limit += at_limit ? 1 : 0;
}

template <IkLevel Level, LimitRows Limits>
Run pkc_mpc(const ObstacleScenario& sc, const std::string& name, double control_weight)
{
  using Controller = PredictiveController<models::Planar4, kNodes, Level, Limits, ObstacleObjective>;
  using Motion = ExecutedMotion<models::Planar4, Level, ObstacleObjective>;
  PredictiveControllerSettings s;
  s.initial_guess = InitialGuess::shifted_previous;
  s.asc_gain = 1.0;
  s.sqp.max_iterations = 100;
  s.sqp.stationarity_tolerance = 1e-6;
  s.sqp.complementarity_tolerance = 1e-6;
  s.sqp.feasibility_tolerance = 1e-8;
  const ObstacleObjective objective = sc.objective(control_weight);
  auto controller = std::make_unique<Controller>(planar, objective, PkcSettings{}, s);
  auto probe = std::make_unique<typename Controller::Problem>(planar, objective, PkcSettings{});
  Motion motion(planar, objective, PkcSettings{}, sc.q0, kServoPeriod);
  Run r;
  r.name = name;
  r.level = Level;
  r.control_weight = control_weight;
  r.has_acceleration_rows = Limits.acceleration;
  r.min_distance = std::numeric_limits<double>::infinity();
  Scorer scorer(sc, r);
  scorer.sample(motion);
  const int cycles = static_cast<int>(std::lround(sc.duration / (kStepsPerCycle * kServoPeriod)));
  auto solve_hook = [&](int cycle, auto&& solve_now) {
    progress("B4 " + name + ": cycle " + std::to_string(cycle) + "/" + std::to_string(cycles));
    const PlannerStatus status = solve_now();
    ++r.solves;
    if (status != PlannerStatus::done) {
      ++r.failed;
    } else if constexpr (Limits.acceleration) {
      record_acceleration_rows(*probe, controller->problem(), controller->plan(), r);
    }
    return status;
  };
  auto step_hook = [&](const Motion& m) { scorer.sample(m); };
  run_receding_horizon(*controller, motion, sc.line, sc.duration, kServoPeriod, kStepsPerCycle, solve_hook, step_hook);
  scorer.finish(motion, objective.collision_weight);
  return r;
}

// Largest joint-position difference between two executed motions; infinite if they differ in length.
double max_difference(const Run& a, const Run& b)
{
  if (a.q.size() != b.q.size()) {
    return std::numeric_limits<double>::infinity();
  }
  double d = 0.0;
  for (std::size_t i = 0; i < a.q.size(); ++i) {
    d = std::max(d, (a.q[i] - b.q[i]).cwiseAbs().maxCoeff());
  }
  return d;
}

std::string level_name(IkLevel level) { return level == IkLevel::velocity ? "velocity" : "acceleration"; }

std::string completed_cell(const Run& r)
{
  return r.completed ? "yes" : "no, stopped at t = " + format(r.end_time, 3) + " s";
}

std::string failed_cell(const Run& r)
{
  return r.solves == 0 ? "n/a" : std::to_string(r.failed) + " / " + std::to_string(r.solves);
}

std::string acceleration_rows_cell(const Run& r)
{
  if (!r.has_acceleration_rows) {
    return "no rows";
  }
  return std::to_string(r.solves_at_acceleration_limit) + " / " + std::to_string(r.solves - r.failed);
}

std::string weight_cell(double w)
{
  std::ostringstream s;
  s << w;
  return s.str();
}

}  // namespace

std::string run_b4_smoothness(const BenchOptions&, OutputFiles& files)
{
  const ObstacleScenario sc;
  Run damped = pkc_mpc<IkLevel::velocity, kAllLimits>(sc, "damped velocity", 0.1);
  const Run damped_without_rows =
      pkc_mpc<IkLevel::velocity, kVelocityRowLimits>(sc, "damped velocity without qdd rows", 0.1);
  const bool rows_never_active = damped.solves_at_acceleration_limit == 0;
  damped.name = std::string("damped velocity (20 l_CA + 0.1 l_u, qdd rows: ") +
                (rows_never_active ? "never active)" : "active)");
  std::vector<Run> rows;
  rows.push_back(rmrc<IkLevel::velocity>(sc, "RMRC, velocity level (u = 0)"));
  rows.push_back(rmrc<IkLevel::acceleration>(sc, "RMRC, acceleration level (u = 0)"));
  rows.push_back(pkc_mpc<IkLevel::velocity, kVelocityRowLimits>(sc, "PKC velocity level (20 l_CA + l_u)", 1.0));
  rows.push_back(damped);
  rows.push_back(pkc_mpc<IkLevel::acceleration, kAllLimits>(sc, "PKC acceleration level (20 l_CA + l_u)", 1.0));
  std::vector<Run> sweep;
  const Run unlimited = pkc_mpc<IkLevel::velocity, kVelocityRowLimits>(sc, "velocity level without qdd rows",
                                                                       kSweepWeights.back());
  for (const double w : kSweepWeights) {
    sweep.push_back(pkc_mpc<IkLevel::velocity, kAllLimits>(sc, "velocity level, w_u = " + weight_cell(w), w));
    sweep.push_back(pkc_mpc<IkLevel::acceleration, kAllLimits>(sc, "acceleration level, w_u = " + weight_cell(w), w));
  }
  progress_done();

  std::ostringstream md;
  md << "### B4 — smoothness on planar4-obstacle, MPC mode (seed Fig. 4)\n\n"
        "T_PKC = 1 s (11 nodes), MPC period 100 ms, executed at 1 kHz; jerk and acceleration by differences "
        "of the executed joint velocity at 1 ms. L = 20 L_CA + L_u is the executed cost at benchmarks.md's "
        "weights for every row (L_CA, L_u: the integrals of l_CA and l_u over the motion). Failed cycles: "
        "solves (the pre-motion plan included) whose plan was not taken. Completed: the motion ran to "
        "T = 3.8 s; a motion that stops early is scored only up to where it stopped.\n\n";
  MarkdownTable t({"variant", "max abs(qdd) [rad/s^2]", "RMS jerk [rad/s^3]", "min obstacle distance [m]",
                   "L = 20 L_CA + L_u", "failed cycles", "completed"});
  for (const auto& r : rows) {
    t.add_row({r.name, format(r.max_qdd, 2), format(r.rms_jerk, 1), format(r.min_distance, 3), format(r.spec_cost, 5),
               failed_cell(r), completed_cell(r)});
  }
  md << t.str() << "\n";
  const double difference = max_difference(damped, damped_without_rows);
  md << "The damped variant's only term beyond the weight 0.1 is our reading of the seed's damping term, the "
        "joint-acceleration limit rows (3d) (abs(qdd) <= "
     << format(planar.qdd_max[0], 0) << " rad/s^2). At its " << damped.solves - damped.failed << " solutions "
     << damped.solves_at_acceleration_limit << " had a row at its bound; the planned abs(qdd) peaked at "
     << format(damped.peak_planned_qdd, 2) << " rad/s^2. Run without the rows, it executes "
     << (difference == 0.0 ? std::string("the identical motion")
                           : "a motion that differs by up to " + format(difference, 6) + " rad")
     << " (min distance " << format(damped_without_rows.min_distance, 3) << " m, RMS jerk "
     << format(damped_without_rows.rms_jerk, 1) << " rad/s^3). "
     << (difference == 0.0 ? "So the rows never change the motion: the variant differs from the velocity row only by "
                             "the smaller weight on l_u, and damps nothing.\n\n"
                           : "So the rows change the motion.\n\n");

  md << "Sweep of w_u in l = 20 l_CA + w_u l_u, both levels with every limit row of (3d), otherwise the "
        "settings above (the velocity level's w_u = 0.1 is the damped row). Without the acceleration rows, "
        "the velocity level at w_u = "
     << weight_cell(unlimited.control_weight) << " reaches max abs(qdd) " << format(unlimited.max_qdd, 2)
     << " rad/s^2 (min distance " << format(unlimited.min_distance, 3) << " m, RMS jerk "
     << format(unlimited.rms_jerk, 1)
     << " rad/s^3). \"qdd limit reached\": solutions with an acceleration row at its bound, of the solutions.\n\n";
  MarkdownTable st({"level", "w_u", "min obstacle distance [m]", "max abs(qdd) [rad/s^2]", "RMS jerk [rad/s^3]",
                    "L_CA", "L_u", "qdd limit reached", "failed cycles", "completed"});
  for (const auto& r : sweep) {
    st.add_row({level_name(r.level), weight_cell(r.control_weight), format(r.min_distance, 3), format(r.max_qdd, 2),
                format(r.rms_jerk, 1), format(r.collision_cost, 5), format(r.control_cost, 4),
                acceleration_rows_cell(r), failed_cell(r), completed_cell(r)});
  }
  md << st.str() << "\n";

  // Fig. 4 compares the levels where both keep clear of the obstacle: each acceleration-level
  // point that does, beside the velocity-level point of the sweep with the nearest clearance.
  md << "At equal clearance: each acceleration-level point that keeps clear (min distance > 0), beside the "
        "velocity-level point with the nearest min distance.\n\n";
  MarkdownTable eq({"w_u (acceleration / velocity)", "min obstacle distance [m]", "max abs(qdd) [rad/s^2]",
                    "RMS jerk [rad/s^3]", "RMS jerk velocity / acceleration"});
  for (const auto& a : sweep) {
    if (a.level != IkLevel::acceleration || !(a.min_distance > 0.0) || !a.completed) {
      continue;
    }
    const Run* nearest = nullptr;
    const auto gap = [&](const Run& v) { return std::abs(v.min_distance - a.min_distance); };
    for (const auto& v : sweep) {
      if (v.level == IkLevel::velocity && v.completed && (nearest == nullptr || gap(v) < gap(*nearest))) {
        nearest = &v;
      }
    }
    if (nearest == nullptr) {
      continue;
    }
    eq.add_row({weight_cell(a.control_weight) + " / " + weight_cell(nearest->control_weight),
                format(a.min_distance, 3) + " / " + format(nearest->min_distance, 3),
                format(a.max_qdd, 2) + " / " + format(nearest->max_qdd, 2),
                format(a.rms_jerk, 1) + " / " + format(nearest->rms_jerk, 1),
                format(nearest->rms_jerk / a.rms_jerk, 1) + "x"});
  }
  md << eq.str() << "\n";

  Plot cost;
  cost.title = "B4: collision-avoidance cost l_CA (seed Figs. 2e, 4 top)";
  cost.x_label = "t [s]";
  cost.y_label = "l_CA";
  Plot vel;
  vel.title = "B4: joint 4 velocity (seed Fig. 4 bottom)";
  vel.x_label = "t [s]";
  vel.y_label = "qd4 [rad/s]";
  vel.bands = {{planar.qd_max[3], planar.qd_max[3] + 0.5}, {-planar.qd_max[3] - 0.5, -planar.qd_max[3]}};
  for (const auto* r : {&rows[0], &rows[2], &rows[3], &rows[4]}) {
    cost.series.push_back({r->name, r->t, r->l_ca});
    vel.series.push_back({r->name, r->t, r->qd4});
  }
  Plot jerk;
  jerk.title = "B4: RMS jerk against clearance, w_u = 1 ... 0.001";
  jerk.x_label = "min obstacle distance [m]";
  jerk.y_label = "RMS jerk [rad/s^3]";
  jerk.log_y = true;
  jerk.markers = true;
  for (const IkLevel level : {IkLevel::velocity, IkLevel::acceleration}) {
    PlotSeries s{level_name(level) + " level", {}, {}};
    for (const auto& r : sweep) {
      if (r.level == level) {
        s.x.push_back(r.min_distance);
        s.y.push_back(r.rms_jerk);
      }
    }
    jerk.series.push_back(s);
  }
  files.svg("b4_collision_cost.svg", cost);
  files.svg("b4_joint4_velocity.svg", vel);
  files.svg("b4_jerk_vs_clearance.svg", jerk);
  files.csv("b4_smoothness.csv",
            {"t", "lca_velocity", "lca_damped", "lca_acceleration", "qd4_velocity", "qd4_damped", "qd4_acceleration",
             "lca_rmrc", "qd4_rmrc"},
            {rows[2].t, rows[2].l_ca, rows[3].l_ca, rows[4].l_ca, rows[2].qd4, rows[3].qd4, rows[4].qd4, rows[0].l_ca,
             rows[0].qd4});
  // One row per variant; "acceleration_rows_at_limit" is -1 for a variant without those rows.
  const auto table_columns = [](const std::vector<Run>& runs) {
    std::vector<std::vector<double>> c(11);
    for (const auto& r : runs) {
      c[0].push_back(r.control_weight);
      c[1].push_back(r.min_distance);
      c[2].push_back(r.max_qdd);
      c[3].push_back(r.rms_jerk);
      c[4].push_back(r.collision_cost);
      c[5].push_back(r.control_cost);
      c[6].push_back(r.spec_cost);
      c[7].push_back(r.failed);
      c[8].push_back(r.solves);
      c[9].push_back(r.completed ? 1.0 : 0.0);
      c[10].push_back(r.has_acceleration_rows ? r.solves_at_acceleration_limit : -1);
    }
    return c;
  };
  const std::vector<std::string> columns = {"control_weight", "min_distance", "max_abs_qdd", "rms_jerk",
                                            "L_CA", "L_u", "L", "failed_cycles", "solves", "completed",
                                            "acceleration_rows_at_limit"};
  const auto header = [&](const std::string& first) {
    std::vector<std::string> h = {first};
    h.insert(h.end(), columns.begin(), columns.end());
    return h;
  };
  files.csv("b4_variants.csv", header("variant"), table_columns(rows),
            {"rmrc_velocity", "rmrc_acceleration", "pkc_velocity", "damped_velocity", "pkc_acceleration"});
  std::vector<std::string> levels;
  for (const auto& r : sweep) {
    levels.push_back(level_name(r.level));
  }
  files.csv("b4_weight_sweep.csv", header("level"), table_columns(sweep), levels);
  md << "Figures: `b4_collision_cost.svg`, `b4_joint4_velocity.svg`, `b4_jerk_vs_clearance.svg`; data: "
        "`b4_smoothness.csv`, `b4_variants.csv`, `b4_weight_sweep.csv`.\n\n";
  std::cout << md.str() << std::flush;
  return md.str();
}

}  // namespace pkc::bench
