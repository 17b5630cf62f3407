#pragma once
// The MPC task's narrow view of a nullspace planner (the PKC, or the ASC planner until it lands):
// begin() with the predicted state at the plan's start, then step() in bounded, resumable slices
// of work units until done or failed, then plan(). A work unit is whatever the planner counts
// (a rollout node, an SQP iteration): what matters is that step(n) does bounded work.

#include "control/pkc/nullspace_plan.hpp"
#include "firmware/tasks/command_integrator.hpp"

#include <Eigen/Core>

#include <concepts>
#include <cstdint>
#include <utility>

namespace pkc::firmware {

enum class PlannerStatus : std::uint8_t { running, done, failed };

template <int N>
struct MpcSnapshot {
  std::int64_t t_ns = 0;                                            // plan start: node 0's time
  JointCommand<N> state;                                            // predicted state at t_ns
  Eigen::Matrix<double, N, 1> u_applied = Eigen::Matrix<double, N, 1>::Zero();  // control at t_ns under the old plan (continuity)
  std::uint32_t cycle = 0;                                          // MPC cycle index
};

template <typename P, int N, int K>
concept NullspacePlanner = requires(P planner, const P& const_planner, const MpcSnapshot<N>& snapshot,
                                    std::int64_t plan_start_ns, int work_units) {
  { planner.begin(snapshot, plan_start_ns) } -> std::same_as<void>;
  { planner.step(work_units) } -> std::same_as<PlannerStatus>;
  { const_planner.plan() } -> std::same_as<const NullspacePlan<N, K>&>;
};

}  // namespace pkc::firmware
