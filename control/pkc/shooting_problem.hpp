#pragma once
// Direct single shooting of the PKC problem (seed Sec. III-A b): the decision variables are the
// nullspace controls u_k only; the joint trajectory follows by forward simulation of the
// differential IK, forward Euler on velocity level (seed eq. 12) or the explicit Newmark scheme on
// acceleration level (eqs. 17b, 17c). Gradients are analytic: forward sensitivities (eqs. 13–17)
// stored block-wise, exploiting that dq_k/du_j = 0 for j >= k (lower block-triangular), or, for
// the objective alone, one adjoint (reverse) sweep.
//
// The class is an NLP for optim::SqpSolver: inequality rows g(x) <= 0 are the joint limits (3d)
// selected by `Limits`, two rows (upper, lower) per joint and node. With `FixFirst` the first
// control is not a variable but the last applied one (the MPC continuity constraint).

#include "control/ik/differential_ik.hpp"
#include "control/pkc/pkc_horizon.hpp"
#include "optim/types.hpp"

#include <Eigen/Core>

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
  static constexpr int num_inequality = 2 * N * (position_nodes + velocity_nodes + acceleration_nodes);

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
    if (!rollout(x, Derivatives::none, false)) {
      return false;
    }
    f = objective_value();
    fill_limit_values(g);
    return true;
  }

  bool evaluate_gradients(const X& x, X& grad_f, optim::Matrix<num_equality, num_variables>&,
                          optim::Matrix<num_inequality, num_variables>& dg)
  {
    const bool need_sensitivities = num_inequality > 0 || gradient_method_ == ObjectiveGradient::forward_sensitivity;
    if (!rollout(x, Derivatives::first_order, need_sensitivities)) {
      return false;
    }
    if (gradient_method_ == ObjectiveGradient::adjoint && velocity_level) {
      adjoint_gradient(grad_f);
    } else {
      sensitivity_gradient(grad_f);
    }
    fill_limit_jacobian(dg);
    return true;
  }

  // The simulated joint trajectory of the last rollout (for plans, warm starts and plots).
  [[nodiscard]] const Vec& q(int k) const { return q_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] const Vec& qd(int k) const { return qd_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] double stage_cost_at(int k) const { return l_[static_cast<std::size_t>(k)]; }

private:
  template <typename T>
  using Nodes = std::array<T, static_cast<std::size_t>(K)>;
  template <typename T>
  using NodePairs = std::array<std::array<T, static_cast<std::size_t>(K)>, static_cast<std::size_t>(K)>;
  static constexpr auto at(int k) { return static_cast<std::size_t>(k); }

  // Simulates the horizon; with derivatives, also the local Jacobians A_k = df/dq (A_qd on
  // acceleration level), B_k = df/du = N_k and the cost gradients, and optionally the sensitivities.
  bool rollout(const X& x, Derivatives derivatives, bool with_sensitivities)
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
    if (with_sensitivities) {
      propagate_sensitivities(n_nodes);
    }
    return true;
  }

  // Seed eqs. (14) and (17): block (k, j) holds d(.)_k / du_j; zero for j > k (and j = k for q).
  void propagate_sensitivities(int n_nodes)
  {
    const double h = horizon_.h;
    for (int j = 0; j < K; ++j) {
      Sq_[0][at(j)].setZero();
      Sqd_[0][at(j)].setZero();
    }
    for (int k = 0; k < n_nodes; ++k) {
      for (int j = 0; j <= k; ++j) {
        const Mat& Sq = Sq_[at(k)][at(j)];
        if constexpr (velocity_level) {
          Mat& Sqd = Sqd_[at(k)][at(j)];
          Sqd.noalias() = A_[at(k)] * Sq;
          if (j == k) {
            Sqd += B_[at(k)];
          }
          if (k + 1 < K) {
            Sq_[at(k + 1)][at(j)] = Sq + h * Sqd;
          }
        } else {
          const Mat& Sqd = Sqd_[at(k)][at(j)];
          Mat& Sqdd = Sqdd_[at(k)][at(j)];
          Sqdd.noalias() = A_[at(k)] * Sq;
          Sqdd.noalias() += Aqd_[at(k)] * Sqd;
          if (j == k) {
            Sqdd += B_[at(k)];
          }
          if (k + 1 < K) {
            Sqd_[at(k + 1)][at(j)] = Sqd + h * Sqdd;
            Sq_[at(k + 1)][at(j)] = Sq + h * Sqd + (0.5 * h * h) * Sqdd;
          }
        }
      }
      if (k + 1 < K) {
        Sq_[at(k + 1)][at(k + 1)].setZero();
        Sqd_[at(k + 1)][at(k + 1)].setZero();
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

  // Seed eq. (16), summed with the trapezoidal weights of (4a).
  void sensitivity_gradient(X& grad) const
  {
    grad.setZero();
    for (int k = 0; k < horizon_.node_count; ++k) {
      const double w = horizon_.weight(k);
      for (int j = first_free; j <= k; ++j) {
        grad.template segment<N>((j - first_free) * N).noalias() += w * Sq_[at(k)][at(j)].transpose() * lq_[at(k)];
      }
      if (k >= first_free) {
        grad.template segment<N>((k - first_free) * N) += w * lu_[at(k)];
      }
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

  template <typename G>
  static void limit_pair(G& g, int row, const Vec& value, const std::array<double, N>& lo, const std::array<double, N>& hi,
                         bool active)
  {
    for (int i = 0; i < N; ++i) {
      g(row + i) = active ? value(i) - hi[at(i)] : -1.0;
      g(row + N + i) = active ? lo[at(i)] - value(i) : -1.0;
    }
  }

  void fill_limit_values(optim::Vector<num_inequality>& g) const
  {
    int row = 0;
    const int n_nodes = horizon_.node_count;
    std::array<double, N> neg_qd{};
    std::array<double, N> neg_qdd{};
    for (int i = 0; i < N; ++i) {
      neg_qd[at(i)] = -model_.qd_max[at(i)];
      neg_qdd[at(i)] = -model_.qdd_max[at(i)];
    }
    for (int n = 0; n < position_nodes; ++n, row += 2 * N) {
      const int k = 1 + n;
      limit_pair(g, row, q_[at(k)], model_.q_min, model_.q_max, k < n_nodes);
    }
    for (int n = 0; n < velocity_nodes; ++n, row += 2 * N) {
      const int k = velocity_first_node + n;
      limit_pair(g, row, qd_[at(k)], neg_qd, model_.qd_max, k < n_nodes);
    }
    for (int n = 0; n < acceleration_nodes; ++n, row += 2 * N) {
      const int k = acceleration_first_node + n;
      limit_pair(g, row, k < n_nodes ? acceleration(k) : Vec::Zero().eval(), neg_qdd, model_.qdd_max, k < n_nodes);
    }
  }

  // Writes +S (upper row) and -S (lower row) for block column j.
  template <typename D>
  static void jacobian_pair(D& dg, int row, int col, const Mat& S)
  {
    dg.template block<N, N>(row, col) = S;
    dg.template block<N, N>(row + N, col) = -S;
  }

  [[nodiscard]] Mat acceleration_sensitivity(int k, int j) const
  {
    if constexpr (!velocity_level) {
      return Sqdd_[at(k)][at(j)];
    }
    const int last = horizon_.node_count - 1;
    const double h = horizon_.h;
    auto Sqd = [&](int node) -> Mat { return j <= node ? Sqd_[at(node)][at(j)] : Mat::Zero().eval(); };
    if (k == 0) {
      return (Sqd(1) - Sqd(0)) / h;
    }
    if (k == last) {
      return (Sqd(k) - Sqd(k - 1)) / h;
    }
    return (Sqd(k + 1) - Sqd(k - 1)) / (2.0 * h);
  }

  void fill_limit_jacobian(optim::Matrix<num_inequality, num_variables>& dg) const
  {
    if constexpr (num_inequality > 0) {
      dg.setZero();
      int row = 0;
      const int n_nodes = horizon_.node_count;
      for (int n = 0; n < position_nodes; ++n, row += 2 * N) {
        const int k = 1 + n;
        for (int j = first_free; j < k && k < n_nodes; ++j) {
          jacobian_pair(dg, row, (j - first_free) * N, Sq_[at(k)][at(j)]);
        }
      }
      for (int n = 0; n < velocity_nodes; ++n, row += 2 * N) {
        const int k = velocity_first_node + n;
        const int last_j = velocity_level ? k : k - 1;
        for (int j = first_free; j <= last_j && k < n_nodes; ++j) {
          jacobian_pair(dg, row, (j - first_free) * N, Sqd_[at(k)][at(j)]);
        }
      }
      for (int n = 0; n < acceleration_nodes; ++n, row += 2 * N) {
        const int k = acceleration_first_node + n;
        const int last_j = velocity_level ? std::min(k + 1, n_nodes - 1) : k;
        for (int j = first_free; j <= last_j && k < n_nodes; ++j) {
          jacobian_pair(dg, row, (j - first_free) * N, acceleration_sensitivity(k, j));
        }
      }
    }
  }

  const Model& model_;
  Objective objective_;
  PkcSettings settings_;
  Horizon horizon_;
  ObjectiveGradient gradient_method_ = ObjectiveGradient::forward_sensitivity;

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
  NodePairs<Mat> Sq_{};
  NodePairs<Mat> Sqd_{};
  NodePairs<Mat> Sqdd_{};
};

}  // namespace pkc
