#pragma once
// Closed-loop execution of the PKC in MPC mode (seed Fig. 1b) at the servo rate: while the
// motion executes the current plan for one MPC period, the next horizon is solved from the state
// predicted by integrating the currently applied control over that period; the new plan takes
// over exactly at the period boundary, its first control fixed to the one in force there.
// Used by tests and the benchmark tool; the firmware runs the same protocol on its executive.

#include "control/pkc/nullspace_plan.hpp"

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace pkc {

struct RecedingHorizonStats {
  int cycles = 0;
  // Solves whose plan was not taken: the previous one kept running, or, for the first horizon,
  // none (u = 0, RMRC) until a later solve succeeds.
  int failed_solves = 0;
};

// solve_hook(cycle, solve) must call solve() (it returns the PlannerStatus) — e.g. to time it;
// step_hook(motion) is called after every servo step.
template <typename Controller, typename Motion, typename Trajectory, typename SolveHook, typename StepHook>
RecedingHorizonStats run_receding_horizon(Controller& controller, Motion& motion, const Trajectory& trajectory,
                                          double duration, double h_rt, int steps_per_cycle, SolveHook&& solve_hook,
                                          StepHook&& step_hook)
{
  using Vec = typename Controller::Vec;
  const auto ns = [](double t) { return static_cast<std::int64_t>(std::llround(t * 1e9)); };
  RecedingHorizonStats stats;
  // The first horizon is planned before the motion starts. Its status counts like any other: a
  // failed first solve leaves the controller's plan as it was, which for a controller reused from
  // another motion is that motion's last plan, so the motion starts on an empty plan instead.
  const auto first = solve_hook(0, [&] { return controller.solve(trajectory, 0.0, motion.q(), motion.qd(), Vec::Zero().eval()); });
  std::decay_t<decltype(controller.plan())> plan{};
  if (first == decltype(first)::done) {
    plan = controller.plan();
  } else {
    ++stats.failed_solves;
  }
  const int total_steps = static_cast<int>(std::llround(duration / h_rt));
  for (int step = 0; step < total_steps; step += steps_per_cycle) {
    const double t_next = (step + steps_per_cycle) * h_rt;
    Motion predicted = motion;
    for (int i = 0; i < steps_per_cycle; ++i) {
      const double t = (step + i) * h_rt;
      if (!predicted.step(trajectory.at(t), interpolate(plan, ns(t)))) {
        return stats;  // the motion itself reaches the same failure within this cycle
      }
    }
    const Vec u_applied = interpolate(plan, ns(t_next));
    const auto status = solve_hook(stats.cycles + 1, [&] {
      return controller.solve(trajectory, t_next, predicted.q(), predicted.qd(), u_applied);
    });
    for (int i = 0; i < steps_per_cycle && step + i < total_steps; ++i) {
      const double t = (step + i) * h_rt;
      if (!motion.step(trajectory.at(t), interpolate(plan, ns(t)))) {
        return stats;
      }
      step_hook(motion);
    }
    ++stats.cycles;
    if (status == decltype(status)::done) {
      plan = controller.plan();
    } else {
      ++stats.failed_solves;
    }
  }
  return stats;
}

}  // namespace pkc
