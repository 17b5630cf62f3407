#pragma once
// The PKC's output: nullspace controls u_1..u_K at nodes spaced h_PKC apart, valid from a start
// time on, and their linear interpolation to the servo rate (seed eq. 11a).

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace pkc {

template <int N, int K>
struct NullspacePlan {
  static constexpr int dof = N;
  static constexpr int max_nodes = K;

  std::int64_t start_ns = 0;    // time of node 0
  std::int64_t node_spacing_ns = 100'000'000;  // h_PKC
  int node_count = 0;           // nodes in use, <= K
  std::uint32_t sequence = 0;   // increases with every published plan
  // The executing servo's epoch (its controlled stops so far) in the state the plan was predicted
  // from: a servo stopped since then has restarted from another state and does not take it.
  std::uint32_t servo_epoch = 0;
  // Zero, not Eigen's uninitialised default: nodes past node_count are copied and compared too.
  std::array<Eigen::Matrix<double, N, 1>, K> u = zero_controls();

  [[nodiscard]] std::int64_t end_ns() const
  {
    return start_ns + (node_count > 0 ? (node_count - 1) * node_spacing_ns : 0);
  }
  [[nodiscard]] bool covers(std::int64_t t_ns) const
  {
    return node_count > 0 && t_ns >= start_ns && t_ns <= end_ns();
  }
  static std::array<Eigen::Matrix<double, N, 1>, K> zero_controls()
  {
    std::array<Eigen::Matrix<double, N, 1>, K> zero;
    for (auto& node : zero) {
      node.setZero();
    }
    return zero;
  }

  // Every control in use is finite (a plan with NaN or Inf must never reach the servo).
  [[nodiscard]] bool controls_finite() const
  {
    for (int k = 0; k < node_count; ++k) {
      if (!u[static_cast<std::size_t>(k)].allFinite()) {
        return false;
      }
    }
    return true;
  }
};

// Seed eq. (11a): u(t) = u_k + (u_{k+1} - u_k) (t - t_k) / (t_{k+1} - t_k). Held constant outside
// the covered interval (the caller decides whether a plan that no longer covers t is stale).
template <int N, int K>
Eigen::Matrix<double, N, 1> interpolate(const NullspacePlan<N, K>& plan, std::int64_t t_ns)
{
  if (plan.node_count <= 0) {
    return Eigen::Matrix<double, N, 1>::Zero();
  }
  if (t_ns <= plan.start_ns) {
    return plan.u[0];
  }
  const auto last = static_cast<std::size_t>(plan.node_count - 1);
  if (plan.node_spacing_ns <= 0) {
    return plan.u[last];  // a plan without spacing covers only its start (and must not divide by 0)
  }
  const std::int64_t offset = t_ns - plan.start_ns;
  const std::int64_t k = offset / plan.node_spacing_ns;
  if (k >= plan.node_count - 1) {
    return plan.u[last];
  }
  const double s = static_cast<double>(offset - k * plan.node_spacing_ns) / static_cast<double>(plan.node_spacing_ns);
  const auto i = static_cast<std::size_t>(k);
  return plan.u[i] + s * (plan.u[i + 1] - plan.u[i]);
}

}  // namespace pkc
