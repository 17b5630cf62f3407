#pragma once
// A genuine (if local) nullspace planner: the ASC law evaluated along the predicted horizon.
// From the predicted initial state it rolls the velocity-level IK (seed eq. 1) forward by Euler
// with `substeps` steps per node interval; at node j >= 1 it sets u_j = -k grad l(q(t_j)) and
// holds u_j over the interval to t_{j+1} (explicit in u, so each node costs one gradient); node 0
// is the control in force at the plan's start, the continuity constraint between horizons. One
// work unit = one node. The executed motion then interpolates these nodes (eq. 11a), like any plan.

#include "control/ik/chain_evaluation.hpp"
#include "control/ik/differential_ik.hpp"
#include "control/pkc/nullspace_plan.hpp"
#include "firmware/tasks/asc_law.hpp"
#include "firmware/tasks/planner.hpp"
#include "firmware/tasks/timed_reference.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace pkc::firmware {

struct AscPlannerSettings {
  AscLaw law;
  IkGains gains;
  PseudoInverseSettings pseudo_inverse;
  std::int64_t node_spacing_ns = 100'000'000;  // h_PKC
  int node_count = 16;                         // T_PKC = 1.5 s with h_PKC = 0.1 s
  int substeps = 10;                           // rollout steps per node interval
};

template <int N, int M, int C, int K, typename Trajectory>
class AscPlanner {
public:
  using Plan = NullspacePlan<N, K>;

  AscPlanner(const RobotModel<N, M, C>& model, const TimedReference<M, Trajectory>& reference,
             const AscPlannerSettings& settings)
      : model_(&model), reference_(reference), settings_(settings)
  {
  }

  void begin(const MpcSnapshot<N>& snapshot, std::int64_t plan_start_ns)
  {
    q_ = snapshot.state.q;
    u_applied_ = snapshot.u_applied;
    node_ = 0;
    plan_.start_ns = plan_start_ns;
    plan_.node_spacing_ns = settings_.node_spacing_ns;
    plan_.node_count = settings_.node_count < K ? settings_.node_count : K;
    status_ = plan_.node_count > 0 ? PlannerStatus::running : PlannerStatus::failed;
  }

  PlannerStatus step(int work_units)
  {
    for (int w = 0; w < work_units && status_ == PlannerStatus::running; ++w) {
      plan_node();
    }
    return status_;
  }

  [[nodiscard]] const Plan& plan() const { return plan_; }

private:
  // The chain at q_; at a singular configuration there is no J# to follow, and the plan fails.
  bool evaluate_at_q(Derivatives derivatives)
  {
    if (evaluate_chain(*model_, q_, settings_.pseudo_inverse, derivatives, eval_) == PseudoInverseStatus::singular) {
      status_ = PlannerStatus::failed;
      return false;
    }
    return true;
  }

  void plan_node()
  {
    const std::int64_t t_node = plan_.start_ns + node_ * plan_.node_spacing_ns;
    if (!evaluate_at_q(settings_.law.needs())) {
      return;
    }
    const Eigen::Matrix<double, N, 1> u = node_ == 0 ? u_applied_ : settings_.law.control(*model_, eval_);
    plan_.u[static_cast<std::size_t>(node_)] = u;
    ++node_;
    if (node_ == plan_.node_count) {
      status_ = PlannerStatus::done;
      return;
    }
    const std::int64_t h_ns = plan_.node_spacing_ns / settings_.substeps;
    const double h = static_cast<double>(h_ns) * 1e-9;
    for (int s = 0; s < settings_.substeps; ++s) {
      if (s > 0 && !evaluate_at_q(Derivatives::none)) {
        return;
      }
      q_ += h * velocity_ik(eval_, reference_.at(t_node + s * h_ns), u, settings_.gains);  // seed eq. (1)
    }
    if (!q_.allFinite()) {
      status_ = PlannerStatus::failed;
    }
  }

  const RobotModel<N, M, C>* model_;
  TimedReference<M, Trajectory> reference_;
  AscPlannerSettings settings_;
  ChainEvaluation<N, M> eval_;
  Eigen::Matrix<double, N, 1> q_ = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, 1> u_applied_ = Eigen::Matrix<double, N, 1>::Zero();
  int node_ = 0;
  PlannerStatus status_ = PlannerStatus::failed;
  Plan plan_;
};

}  // namespace pkc::firmware
