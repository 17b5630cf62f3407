#pragma once
// Direct single shooting of the PKC problem (seed Sec. III-A b): the decision variables are the
// nullspace controls u_k only; the joint trajectory follows by forward simulation of the
// differential IK, forward Euler on velocity level (seed eq. 12) or the explicit Newmark scheme on
// acceleration level (eqs. 17b, 17c). Gradients are analytic: forward sensitivities (eqs. 13–17)
// swept one control u_j at a time, exploiting that dq_k/du_j = 0 for j >= k (lower
// block-triangular), so that only one block column of sensitivities is ever stored and each
// entry of the limit Jacobian is written once; and, for the objective, one adjoint (reverse)
// sweep (the default on velocity level) or the same forward sensitivities.
//
// The class is an NLP for optim::SqpSolver: its two-sided inequality rows lower <= g(x) <= upper
// are the joint limits (3d) selected by `Limits`, one row per joint and node. With `FixFirst` the
// first control is not a variable but the last applied one (the MPC continuity constraint).

#include "control/ik/differential_ik.hpp"
#include "control/pkc/pkc_horizon.hpp"
#include "optim/types.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>

namespace pkc {

enum class ObjectiveGradient { forward_sensitivity, adjoint };

template <typename Model, int K, IkLevel Level, LimitRows Limits, bool FixFirst, typename Objective>
class ShootingProblem {
public:
  static constexpr int N = Model::dof;
  static constexpr int M = Model::task_dim;
  static constexpr int first_free = FixFirst ? 1 : 0;
  static constexpr int free_nodes = K - first_free;
  static constexpr bool velocity_level = Level == IkLevel::velocity;

  // Rows per limit kind: positions from node 1 on (q_0 is given); velocities where they depend on
  // a variable; accelerations at every node they depend on a variable.
  static constexpr int position_nodes = Limits.position ? K - 1 : 0;
  static constexpr int velocity_nodes = Limits.velocity ? (velocity_level ? free_nodes : K - 1) : 0;
  static constexpr int acceleration_nodes = Limits.acceleration ? (velocity_level ? K : free_nodes) : 0;
  static constexpr int velocity_first_node = velocity_level ? first_free : 1;
  static constexpr int acceleration_first_node = velocity_level ? 0 : first_free;

  static constexpr int num_variables = N * free_nodes;
  static constexpr int num_equality = 0;
  static constexpr int num_inequality = N * (position_nodes + velocity_nodes + acceleration_nodes);

  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Horizon = PkcHorizon<N, M, K>;
  using X = optim::Vector<num_variables>;

  ShootingProblem(const Model& model, const Objective& objective, const PkcSettings& settings)
      : model_(model), objective_(objective), settings_(settings)
  {
  }

  Horizon& horizon() { return horizon_; }
  const Horizon& horizon() const { return horizon_; }
  void set_objective_gradient(ObjectiveGradient method) { gradient_method_ = method; }
  const Objective& objective() const { return objective_; }
  Objective& objective() { return objective_; }

  void bounds(X& lower, X& upper) const
  {
    lower.setConstant(-std::numeric_limits<double>::infinity());
    upper.setConstant(std::numeric_limits<double>::infinity());
  }

  // The joint limits of the active nodes; rows of nodes beyond node_count are unbounded.
  void inequality_bounds(optim::Vector<num_inequality>& lower, optim::Vector<num_inequality>& upper) const
  {
    constexpr double inf = std::numeric_limits<double>::infinity();
    int row = 0;
    const auto kind = [&](int first, int count, const auto& lo, const auto& hi) {
      for (int k = first; k < first + count; ++k, row += N) {
        const bool active = k < horizon_.node_count;
        for (int i = 0; i < N; ++i) {
          lower(row + i) = active ? lo(i) : -inf;
          upper(row + i) = active ? hi(i) : inf;
        }
      }
    };
    kind(1, position_nodes, [&](int i) { return model_.q_min[at(i)]; }, [&](int i) { return model_.q_max[at(i)]; });
    kind(velocity_first_node, velocity_nodes, [&](int i) { return -model_.qd_max[at(i)]; },
         [&](int i) { return model_.qd_max[at(i)]; });
    kind(acceleration_first_node, acceleration_nodes, [&](int i) { return -model_.qdd_max[at(i)]; },
         [&](int i) { return model_.qdd_max[at(i)]; });
  }

  // Control at node k for the variables x (node 0 is u_previous with FixFirst).
  [[nodiscard]] Vec control(const X& x, int k) const
  {
    if (FixFirst && k == 0) {
      return horizon_.u_previous;
    }
    return x.template segment<N>((k - first_free) * N);
  }

  bool evaluate_functions(const X& x, double& f, optim::Vector<num_equality>&, optim::Vector<num_inequality>& g)
  {
    if (!rollout(x, Derivatives::none)) {
      return false;
    }
    f = objective_value();
    fill_limit_values(g);
    return true;
  }

  bool evaluate_gradients(const X& x, X& grad_f, optim::Matrix<num_equality, num_variables>&,
                          optim::Matrix<num_inequality, num_variables>& dg)
  {
    if (!rollout(x, Derivatives::first_order)) {
      return false;
    }
    const bool adjoint = gradient_method_ == ObjectiveGradient::adjoint && velocity_level;
    if (adjoint) {
      adjoint_gradient(grad_f);
    }
    if (num_inequality > 0 || !adjoint) {
      for (int j = first_free; j < K; ++j) {
        propagate_sensitivities(j);
        if (!adjoint) {
          sensitivity_gradient(j, grad_f);
        }
        fill_limit_jacobian(j, dg);
      }
    }
    return true;
  }

  // The simulated joint trajectory of the last rollout (for plans, warm starts and plots).
  [[nodiscard]] const Vec& q(int k) const { return q_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] const Vec& qd(int k) const { return qd_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] double stage_cost_at(int k) const { return l_[static_cast<std::size_t>(k)]; }

private:
  template <typename T>
  using Nodes = std::array<T, static_cast<std::size_t>(K)>;
  static constexpr auto at(int k) { return static_cast<std::size_t>(k); }

  // Simulates the horizon; with derivatives, also the local Jacobians A_k = df/dq (A_qd on
  // acceleration level), B_k = df/du = N_k and the cost gradients.
  bool rollout(const X& x, Derivatives derivatives)
  {
    const int n_nodes = horizon_.node_count;
    const bool with_derivatives = derivatives == Derivatives::first_order;
    Vec q = horizon_.q_initial;
    Vec qd = horizon_.qd_initial;
    for (int k = 0; k < K; ++k) {
      q_[at(k)] = q;
      if (k >= n_nodes) {
        qd_[at(k)].setZero();
        qdd_[at(k)].setZero();
        l_[at(k)] = 0.0;
        continue;
      }
      const Vec u = control(x, k);
      const auto& ref = horizon_.reference[at(k)];
      // Acceleration level needs dJ/dq for Jdot even without gradients.
      const Derivatives need = velocity_level ? derivatives : Derivatives::first_order;
      if (evaluate_chain(model_, q, settings_.pseudo_inverse, need, eval_) == PseudoInverseStatus::singular) {
        return false;
      }
      const double t = horizon_.t0 + k * horizon_.h;
      if (with_derivatives) {
        l_[at(k)] = objective_(model_, eval_, u, t, &lq_[at(k)], &lu_[at(k)]);
      } else {
        l_[at(k)] = objective_(model_, eval_, u, t, nullptr, nullptr);
      }
      if constexpr (velocity_level) {
        qd = velocity_ik(eval_, ref, u, settings_.gains);
        qd_[at(k)] = qd;
        if (with_derivatives) {
          velocity_ik_derivatives(eval_, ref, u, settings_.gains, A_[at(k)], B_[at(k)]);
        }
        q += horizon_.h * qd;  // seed eq. (12)
      } else {
        qd_[at(k)] = qd;
        const Vec qdd = acceleration_ik(eval_, qd, ref, u, settings_.gains);
        qdd_[at(k)] = qdd;
        if (with_derivatives) {
          acceleration_ik_derivatives(model_, eval_, qd, ref, u, settings_.gains, A_[at(k)], Aqd_[at(k)], B_[at(k)]);
        }
        q += horizon_.h * qd + 0.5 * horizon_.h * horizon_.h * qdd;  // seed eq. (17c) applied to the state
        qd += horizon_.h * qdd;                                     // seed eq. (17b)
      }
      if (!q.allFinite() || !qd.allFinite() || !std::isfinite(l_[at(k)])) {
        return false;
      }
    }
    return true;
  }

  // Seed eqs. (14) and (17) for one control u_j: S_q[k] = dq_k/du_j, S_qd[k] = dqd_k/du_j (the
  // joint velocity on velocity level), S_qdd[k] = dqdd_k/du_j (acceleration level). They are zero
  // up to node j (q_j does not depend on u_j); from there the recursion overwrites them up to the
  // last active node. Readers look back at most two nodes before j (the central-difference
  // acceleration at node j - 1 reads S_qd[j - 2]), so only that window is cleared.
  void propagate_sensitivities(int j)
  {
    const double h = horizon_.h;
    const int n_nodes = horizon_.node_count;
    for (int k = j >= 2 ? j - 2 : 0; k <= j && k < K; ++k) {
      Sq_[at(k)].setZero();
      Sqd_[at(k)].setZero();
      if constexpr (!velocity_level) {
        Sqdd_[at(k)].setZero();
      }
    }
    for (int k = j; k < n_nodes; ++k) {
      const Mat& Sq = Sq_[at(k)];
      if constexpr (velocity_level) {
        Mat& Sqd = Sqd_[at(k)];
        Sqd.noalias() = A_[at(k)] * Sq;
        if (k == j) {
          Sqd += B_[at(k)];
        }
        if (k + 1 < K) {
          Sq_[at(k + 1)] = Sq + h * Sqd;
        }
      } else {
        const Mat& Sqd = Sqd_[at(k)];
        Mat& Sqdd = Sqdd_[at(k)];
        Sqdd.noalias() = A_[at(k)] * Sq;
        Sqdd.noalias() += Aqd_[at(k)] * Sqd;
        if (k == j) {
          Sqdd += B_[at(k)];
        }
        if (k + 1 < K) {
          Sqd_[at(k + 1)] = Sqd + h * Sqdd;
          Sq_[at(k + 1)] = Sq + h * Sqd + (0.5 * h * h) * Sqdd;
        }
      }
    }
  }

  [[nodiscard]] double objective_value() const
  {
    double f = 0.0;  // seed eq. (4a)
    for (int k = 0; k < horizon_.node_count; ++k) {
      f += horizon_.weight(k) * l_[at(k)];
    }
    return f;
  }

  // Seed eq. (16) for the block of u_j, summed with the trapezoidal weights of (4a).
  void sensitivity_gradient(int j, X& grad) const
  {
    auto g = grad.template segment<N>((j - first_free) * N);
    if (j >= horizon_.node_count) {
      g.setZero();
      return;
    }
    g = horizon_.weight(j) * lu_[at(j)];
    for (int k = j + 1; k < horizon_.node_count; ++k) {
      g.noalias() += horizon_.weight(k) * Sq_[at(k)].transpose() * lq_[at(k)];
    }
  }

  // Reverse sweep of the Euler recursion (velocity level): p_k = w_k l_q,k + (I + h A_k)^T p_{k+1},
  // dphi/du_k = w_k l_u,k + h B_k^T p_{k+1}. O(K N^2) instead of O(K^2 N^3).
  void adjoint_gradient(X& grad) const
  {
    const double h = horizon_.h;
    Vec p = Vec::Zero();  // p_{k+1}
    for (int k = horizon_.node_count - 1; k >= 0; --k) {
      const double w = horizon_.weight(k);
      if (k >= first_free) {
        auto g = grad.template segment<N>((k - first_free) * N);
        g = w * lu_[at(k)];
        g.noalias() += h * B_[at(k)].transpose() * p;
      }
      Vec p_k = w * lq_[at(k)] + p;
      p_k.noalias() += h * A_[at(k)].transpose() * p;
      p = p_k;
    }
    for (int k = horizon_.node_count; k < K; ++k) {
      if (k >= first_free) {
        grad.template segment<N>((k - first_free) * N).setZero();
      }
    }
  }

  // Joint acceleration at node k: the simulated one on acceleration level, central differences of
  // the velocities on velocity level (one-sided at the ends), as in the seed.
  [[nodiscard]] Vec acceleration(int k) const
  {
    if constexpr (!velocity_level) {
      return qdd_[at(k)];
    }
    const int last = horizon_.node_count - 1;
    const double h = horizon_.h;
    if (k == 0) {
      return (qd_[1] - qd_[0]) / h;
    }
    if (k == last) {
      return (qd_[at(k)] - qd_[at(k - 1)]) / h;
    }
    return (qd_[at(k + 1)] - qd_[at(k - 1)]) / (2.0 * h);
  }

  // Joint positions, velocities and accelerations of the limit rows (0 beyond the active nodes).
  void fill_limit_values(optim::Vector<num_inequality>& g) const
  {
    if constexpr (num_inequality > 0) {
      int row = 0;
      const int n_nodes = horizon_.node_count;
      const auto kind = [&](int first, int count, const auto& value) {
        for (int k = first; k < first + count; ++k, row += N) {
          g.template segment<N>(row) = k < n_nodes ? value(k) : Vec::Zero().eval();
        }
      };
      kind(1, position_nodes, [&](int k) { return q_[at(k)]; });
      kind(velocity_first_node, velocity_nodes, [&](int k) { return qd_[at(k)]; });
      kind(acceleration_first_node, acceleration_nodes, [&](int k) { return acceleration(k); });
    }
  }

  // The limit rows of `count` consecutive nodes that do not depend on the control in `col`: one
  // contiguous run per column of the column-major Jacobian.
  template <typename D>
  static void zero_rows(D& dg, int row, int col, int count)
  {
    if (count > 0) {
      dg.template middleCols<N>(col).middleRows(row, N * count).setZero();
    }
  }

  [[nodiscard]] Mat acceleration_sensitivity(int k) const
  {
    if constexpr (!velocity_level) {
      return Sqdd_[at(k)];
    }
    const int last = horizon_.node_count - 1;
    const double inv_h = 1.0 / horizon_.h;
    if (k == 0) {
      return (Sqd_[1] - Sqd_[0]) * inv_h;
    }
    if (k == last) {
      return (Sqd_[at(k)] - Sqd_[at(k - 1)]) * inv_h;
    }
    return (Sqd_[at(k + 1)] - Sqd_[at(k - 1)]) * (0.5 * inv_h);
  }

  // Block column of u_j, every row written: per limit kind, a run of zeros for the nodes before
  // the first that depends on u_j, the sensitivities of the sweep up to the last active node,
  // and zeros for the inactive nodes beyond.
  void fill_limit_jacobian(int j, optim::Matrix<num_inequality, num_variables>& dg) const
  {
    if constexpr (num_inequality > 0) {
      const int col = (j - first_free) * N;
      const int n_nodes = horizon_.node_count;
      int row = 0;
      // Nodes first..first + count - 1 of one kind; rows from node `dependent` on depend on u_j.
      const auto kind = [&](int first, int count, int dependent, const auto& sensitivity) {
        const int last = std::min(first + count, n_nodes);  // one past the last active node
        const int begin = std::clamp(dependent, first, std::max(first, last));
        zero_rows(dg, row, col, begin - first);
        for (int k = begin; k < last; ++k) {
          dg.template block<N, N>(row + N * (k - first), col) = sensitivity(k);
        }
        zero_rows(dg, row + N * (std::max(begin, last) - first), col, first + count - std::max(begin, last));
        row += N * count;
      };
      kind(1, position_nodes, j + 1, [&](int k) -> const Mat& { return Sq_[at(k)]; });
      kind(velocity_first_node, velocity_nodes, j, [&](int k) -> const Mat& { return Sqd_[at(k)]; });
      kind(acceleration_first_node, acceleration_nodes, j - 1, [&](int k) { return acceleration_sensitivity(k); });
    }
  }

  const Model& model_;
  Objective objective_;
  PkcSettings settings_;
  Horizon horizon_;
  ObjectiveGradient gradient_method_ = ObjectiveGradient::adjoint;

  ChainEvaluation<N, M> eval_;
  Nodes<Vec> q_{};
  Nodes<Vec> qd_{};
  Nodes<Vec> qdd_{};
  Nodes<double> l_{};
  Nodes<Vec> lq_{};
  Nodes<Vec> lu_{};
  Nodes<Mat> A_{};
  Nodes<Mat> Aqd_{};
  Nodes<Mat> B_{};
  // One block column of the sensitivities, for the control of the current sweep.
  Nodes<Mat> Sq_{};
  Nodes<Mat> Sqd_{};
  Nodes<Mat> Sqdd_{};
};

}  // namespace pkc
