#pragma once
// The methods B1 compares, each solving one global horizon for a random planar4 trajectory.

#include "control/models/planar4.hpp"
#include "control/pkc/weighted_objective.hpp"
#include "control/trajectory/straight_line.hpp"
#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/elapsed.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace pkc::bench {

constexpr int kB1MaxNodes = 51;  // T <= 5.0 s at h_PKC = 0.1 s

using B1Objective = WeightedObjective<4, 2, 4>;
inline B1Objective b1_objective() { return B1Objective{{4.0, 2.0, 1.0, 0.0, 0.3}}; }

struct B1Trajectory {
  int index = 0;
  Eigen::Vector4d q_start = Eigen::Vector4d::Zero();
  StraightLineTrajectory<2> line;
  double duration = 0.0;
  int node_count = 0;
};

struct B1Solution {
  bool ok = false;
  std::vector<Eigen::Vector4d> u_nodes;  // one per node
  double seconds = 0.0;                  // optimisation wall time
  int iterations = 0;                    // or function evaluations, for a method that counts only those
  bool counts_evaluations = false;       // NLopt SLSQP reports evaluations, not iterations
};

struct B1Method {
  std::string id;    // csv column prefix
  std::string name;  // table row
  bool competes = true;  // counted for "fastest" (baselines are not)
  std::function<B1Solution(const B1Trajectory&)> solve;
};

B1Trajectory b1_trajectory(int index);
double b1_executed_cost(const B1Trajectory& tr, const std::vector<Eigen::Vector4d>& u_nodes);
std::vector<B1Method> b1_methods(const BenchOptions& options);

// ASC initial guess of the seed: rollout with u_k = -k grad_q l(q_k), k = 1.
std::vector<Eigen::Vector4d> b1_asc_guess(const B1Trajectory& tr);

// One horizon spanning the whole trajectory (global mode), nodes h_PKC = 0.1 s apart.
template <typename Horizon>
void set_up_global_horizon(Horizon& hz, const B1Trajectory& tr)
{
  hz.node_count = tr.node_count;
  hz.h = 0.1;
  hz.t0 = 0.0;
  hz.q_initial = tr.q_start;
  hz.sample(tr.line);
}

// Node controls stacked into a method's control vector, zero beyond the trajectory's nodes.
template <typename Vector>
Vector stacked_controls(const std::vector<Eigen::Vector4d>& u)
{
  Vector x = Vector::Zero();
  for (std::size_t k = 0; k < u.size(); ++k) {
    x.template segment<4>(static_cast<Eigen::Index>(4 * k)) = u[k];
  }
  return x;
}

}  // namespace pkc::bench

namespace pkc::bench {

// Collocation and the indirect gradient method (b1_transcriptions.cpp).
void append_b1_transcriptions(const BenchOptions& options, std::vector<B1Method>& methods);

}  // namespace pkc::bench
