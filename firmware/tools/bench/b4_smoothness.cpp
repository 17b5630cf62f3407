// B4 — smoothness of the executed motion (seed Fig. 4): PKC in MPC mode (T_PKC = 1 s) on the
// planar4-obstacle scenario, on velocity level, "damped velocity", and on acceleration level.
//
// "Damped velocity" follows the seed's description (l = 20 l_CA + 0.1 l_u); as its damping term we
// add the joint acceleration limits (3d) as hard rows, which bounds how fast the nullspace motion
// may change. The seed does not spell the term out: this is our reading, stated in the table.

#include "control/pkc/executed_motion.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/pkc/receding_horizon.hpp"
#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/obstacle_scenario.hpp"
#include "firmware/tools/bench/report.hpp"

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

namespace pkc::bench {
namespace {

constexpr auto planar = models::planar4();
constexpr int kNodes = 11;  // T_PKC = 1 s

struct Smoothness {
  std::string name;
  double max_qdd = 0.0;
  double rms_jerk = 0.0;
  double min_distance = 0.0;
  int failed = 0;
  std::vector<double> t;
  std::vector<double> l_ca;
  std::vector<double> qd4;
};

template <IkLevel Level, LimitRows Limits>
Smoothness run(const ObstacleScenario& sc, const std::string& name, double control_weight)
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
  Motion motion(planar, objective, PkcSettings{}, sc.q0, 1e-3);
  Smoothness r;
  r.name = name;
  r.min_distance = sc.min_distance(sc.q0);
  Eigen::Vector4d qd_prev = Eigen::Vector4d::Zero();
  Eigen::Vector4d qdd_prev = Eigen::Vector4d::Zero();
  double jerk_sq = 0.0;
  int samples = 0;
  const ObstacleObjective ca_only = [&] {
    ObstacleObjective o = sc.objective(0.0);
    o.collision_weight = 1.0;
    return o;
  }();
  auto step_hook = [&](const Motion& m) {
    const Eigen::Vector4d qdd = (m.qd() - qd_prev) / 1e-3;
    if (samples > 0) {
      const Eigen::Vector4d jerk = (qdd - qdd_prev) / 1e-3;
      jerk_sq += jerk.squaredNorm();
    }
    r.max_qdd = std::max(r.max_qdd, qdd.cwiseAbs().maxCoeff());
    qd_prev = m.qd();
    qdd_prev = qdd;
    ++samples;
    r.min_distance = std::min(r.min_distance, sc.min_distance(m.q()));
    r.t.push_back(m.time());
    r.l_ca.push_back(ca_only(planar, m.evaluation(), Eigen::Vector4d::Zero(), m.time(), nullptr, nullptr));
    r.qd4.push_back(m.qd()(3));
  };
  auto solve_hook = [&](int cycle, auto&& solve_now) {
    progress("B4 " + name + ": cycle " + std::to_string(cycle) + "/38");
    return solve_now();
  };
  const auto stats = run_receding_horizon(*controller, motion, sc.line, sc.duration, 1e-3, 100, solve_hook, step_hook);
  r.failed = stats.failed_solves;
  r.rms_jerk = samples > 1 ? std::sqrt(jerk_sq / (samples - 1)) : 0.0;
  return r;
}

}  // namespace

std::string run_b4_smoothness(const BenchOptions&, OutputFiles& files)
{
  const ObstacleScenario sc;
  std::vector<Smoothness> rows;
  rows.push_back(run<IkLevel::velocity, LimitRows{true, true, false}>(sc, "PKC velocity level (20 l_CA + l_u)", 1.0));
  rows.push_back(run<IkLevel::velocity, LimitRows{true, true, true}>(
      sc, "damped velocity (20 l_CA + 0.1 l_u, qdd rows)", 0.1));
  rows.push_back(run<IkLevel::acceleration, LimitRows{true, true, true}>(sc, "PKC acceleration level (20 l_CA + l_u)", 1.0));
  progress_done();
  std::ostringstream md;
  md << "### B4 — smoothness on planar4-obstacle, MPC mode (seed Fig. 4)\n\n"
        "T_PKC = 1 s (11 nodes), MPC period 100 ms, executed at 1 kHz; jerk and acceleration by differences "
        "of the executed joint velocity at 1 ms.\n\n";
  MarkdownTable t({"variant", "max abs(qdd) [rad/s^2]", "RMS jerk [rad/s^3]", "min obstacle distance [m]", "failed cycles"});
  for (const auto& r : rows) {
    t.add_row({r.name, format(r.max_qdd, 2), format(r.rms_jerk, 1), format(r.min_distance, 3), std::to_string(r.failed)});
  }
  md << t.str() << "\n";
  Plot cost;
  cost.title = "B4: collision-avoidance cost l_CA (seed Figs. 2e, 4 top)";
  cost.x_label = "t [s]";
  cost.y_label = "l_CA";
  Plot vel;
  vel.title = "B4: joint 4 velocity (seed Fig. 4 bottom)";
  vel.x_label = "t [s]";
  vel.y_label = "qd4 [rad/s]";
  vel.bands = {{planar.qd_max[3], planar.qd_max[3] + 0.5}, {-planar.qd_max[3] - 0.5, -planar.qd_max[3]}};
  for (const auto& r : rows) {
    cost.series.push_back({r.name, r.t, r.l_ca});
    vel.series.push_back({r.name, r.t, r.qd4});
  }
  files.svg("b4_collision_cost.svg", cost);
  files.svg("b4_joint4_velocity.svg", vel);
  files.csv("b4_smoothness.csv",
            {"t", "lca_velocity", "lca_damped", "lca_acceleration", "qd4_velocity", "qd4_damped", "qd4_acceleration"},
            {rows[0].t, rows[0].l_ca, rows[1].l_ca, rows[2].l_ca, rows[0].qd4, rows[1].qd4, rows[2].qd4});
  md << "Figures: `b4_collision_cost.svg`, `b4_joint4_velocity.svg`; data: `b4_smoothness.csv`.\n\n";
  std::cout << md.str() << std::flush;
  return md.str();
}

}  // namespace pkc::bench
