#pragma once
// Direct single shooting of the PKC problem (seed Sec. III-A b): the decision variables are the
// nullspace controls u_k only; the joint trajectory follows by forward simulation of the
// differential IK, forward Euler on velocity level (seed eq. 12) or the explicit Newmark scheme on
// acceleration level (eqs. 17b, 17c). Gradients are analytic: forward sensitivities (eqs. 13–17)
// swept one control u_j at a time, exploiting that dq_k/du_j = 0 for j >= k (lower
// block-triangular): the sensitivities of one control are carried from node to node and go
// straight into its block column of the limit Jacobian, each entry written once, none stored;
// and, for the objective, one adjoint (reverse) sweep (the default on velocity level) or the
// same forward sensitivities.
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
#include <type_traits>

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

  // Rows per limit kind, at the nodes where the kind depends on a variable: positions from node
  // 1 + first_free on (q_0 is given, and with FixFirst q_1 follows from it and the fixed u_0),
  // velocities from first_free (velocity level, qd_k = f(q_k, u_k)) or 1 + first_free
  // (acceleration level), accelerations at every node they depend on. A row no variable can
  // change would make every QP inconsistent once the predicted state violated it.
  static constexpr int position_first_node = 1 + first_free;
  static constexpr int position_nodes = Limits.position ? K - position_first_node : 0;
  static constexpr int velocity_first_node = velocity_level ? first_free : 1 + first_free;
  static constexpr int velocity_nodes = Limits.velocity ? K - velocity_first_node : 0;
  static constexpr int acceleration_nodes = Limits.acceleration ? (velocity_level ? K : free_nodes) : 0;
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
    kind(position_first_node, position_nodes, [&](int i) { return model_.q_min[at(i)]; },
         [&](int i) { return model_.q_max[at(i)]; });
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
    differentiate<N>(nullptr, grad_f, dg);
    return true;
  }

  // The rollout with derivatives simulates the same trajectory as the one without (the values
  // are bit-identical), so the functions come at the price of their sums.
  bool evaluate_functions_and_gradients(const X& x, double& f, optim::Vector<num_equality>&,
                                        optim::Vector<num_inequality>& g, X& grad_f,
                                        optim::Matrix<num_equality, num_variables>&,
                                        optim::Matrix<num_inequality, num_variables>& dg)
  {
    if (!rollout(x, Derivatives::first_order)) {
      return false;
    }
    f = objective_value();
    fill_limit_values(g);
    differentiate<N>(nullptr, grad_f, dg);
    return true;
  }

  // Derivatives with respect to coordinates r_k of the free controls in one basis Z (N x C) for
  // all nodes, u_k = Z r_k (nullspace_basis_problem.hpp): grad_r = (d/du) Z and the limit Jacobian
  // times Z, block column by block column, by the same sweep started from B_j Z instead of B_j, so
  // that it carries N x C sensitivities per control instead of N x N. x holds the controls u.
  template <int C>
  using BasisX = optim::Vector<free_nodes * C>;
  template <int C>
  using BasisJacobian = optim::Matrix<num_inequality, free_nodes * C>;

  template <int C>
  bool evaluate_gradients_in_basis(const X& x, const Eigen::Matrix<double, N, C>& Z, BasisX<C>& grad_r,
                                   BasisJacobian<C>& dg)
  {
    static_assert(C < N, "a basis of fewer directions than controls");
    if (!rollout(x, Derivatives::first_order)) {
      return false;
    }
    differentiate<C>(&Z, grad_r, dg);
    return true;
  }

  template <int C>
  bool evaluate_functions_and_gradients_in_basis(const X& x, const Eigen::Matrix<double, N, C>& Z, double& f,
                                                 optim::Vector<num_inequality>& g, BasisX<C>& grad_r,
                                                 BasisJacobian<C>& dg)
  {
    static_assert(C < N, "a basis of fewer directions than controls");
    if (!rollout(x, Derivatives::first_order)) {
      return false;
    }
    f = objective_value();
    fill_limit_values(g);
    differentiate<C>(&Z, grad_r, dg);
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

  // The directions of one control's sweep: the controls themselves (C == N, no Z) or the C < N
  // columns of a basis Z.
  template <int C>
  using Directions = Eigen::Matrix<double, N, C>;

  // grad f and the limit Jacobian from the derivatives of the last rollout, with respect to the
  // controls (C == N, Z unused) or to their coordinates in the basis Z.
  template <int C>
  void differentiate(const Directions<C>* Z, BasisX<C>& grad, BasisJacobian<C>& dg) const
  {
    const bool adjoint = gradient_method_ == ObjectiveGradient::adjoint && velocity_level;
    if (adjoint) {
      adjoint_gradient<C>(Z, grad);
    }
    if (num_inequality > 0 || !adjoint) {
      for (int j = first_free; j < K; ++j) {
        zero_independent_rows<C>(j, dg);
        sweep_sensitivities<C>(j, Z, adjoint ? nullptr : &grad, dg);
      }
    }
  }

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
        if constexpr (!velocity_level) {
          qdd_[at(k)].setZero();
        }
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

  [[nodiscard]] double objective_value() const
  {
    double f = 0.0;  // seed eq. (4a)
    for (int k = 0; k < horizon_.node_count; ++k) {
      f += horizon_.weight(k) * l_[at(k)];
    }
    return f;
  }

  // Reverse sweep of the Euler recursion (velocity level): p_k = w_k l_q,k + (I + h A_k)^T p_{k+1},
  // dphi/du_k = w_k l_u,k + h B_k^T p_{k+1} (times Z in a basis). O(K N^2) instead of O(K^2 N^3).
  template <int C>
  void adjoint_gradient(const Directions<C>* Z, BasisX<C>& grad) const
  {
    const double h = horizon_.h;
    Vec p = Vec::Zero();  // p_{k+1}
    for (int k = horizon_.node_count - 1; k >= 0; --k) {
      const double w = horizon_.weight(k);
      if (k >= first_free) {
        auto g = grad.template segment<C>((k - first_free) * C);
        if constexpr (C == N) {
          g = w * lu_[at(k)];
          g.noalias() += h * B_[at(k)].transpose() * p;
        } else {
          Vec du = w * lu_[at(k)];
          du.noalias() += h * B_[at(k)].transpose() * p;
          g.noalias() = Z->transpose() * du;
        }
      }
      Vec p_k = w * lq_[at(k)] + p;
      p_k.noalias() += h * A_[at(k)].transpose() * p;
      p = p_k;
    }
    for (int k = horizon_.node_count; k < K; ++k) {
      if (k >= first_free) {
        grad.template segment<C>((k - first_free) * C).setZero();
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
    if (last == 0) {
      return Vec::Zero();  // a single active node has no difference, as in CollocationProblem
    }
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
      kind(position_first_node, position_nodes, [&](int k) { return q_[at(k)]; });
      kind(velocity_first_node, velocity_nodes, [&](int k) { return qd_[at(k)]; });
      kind(acceleration_first_node, acceleration_nodes, [&](int k) { return acceleration(k); });
    }
  }

  // The limit rows of one kind: nodes first..first + count - 1 from row `row`, of which those
  // from node `dependent` on depend on the control of the sweep.
  struct RowKind {
    int row;
    int first;
    int count;
    int dependent;
  };

  // Per limit kind for u_j: position rows depend on it from node j + 1 on; velocity rows from j
  // (velocity level: qd_j = f(q_j, u_j)) or j + 1 (acceleration level); acceleration rows from
  // j - 1 (central differences of the velocities) or j.
  [[nodiscard]] static constexpr std::array<RowKind, 3> row_kinds(int j)
  {
    return {RowKind{0, position_first_node, position_nodes, j + 1},
            RowKind{N * position_nodes, velocity_first_node, velocity_nodes, velocity_level ? j : j + 1},
            RowKind{N * (position_nodes + velocity_nodes), acceleration_first_node, acceleration_nodes,
                    velocity_level ? j - 1 : j}};
  }

  // The rows of u_j's block column the sweep does not write: per kind, one contiguous run of the
  // column-major Jacobian for the nodes before the first that depends on u_j and one for the
  // inactive nodes beyond node_count; all of them for a control of an inactive node.
  template <int C>
  void zero_independent_rows(int j, BasisJacobian<C>& dg) const
  {
    if constexpr (num_inequality > 0) {
      const int col = (j - first_free) * C;
      if (j >= horizon_.node_count) {
        dg.template middleCols<C>(col).setZero();
        return;
      }
      const auto zero = [&](int row, int count) {
        if (count > 0) {
          dg.template middleCols<C>(col).middleRows(row, N * count).setZero();
        }
      };
      for (const RowKind& kind : row_kinds(j)) {
        const int end = kind.first + kind.count;
        const int begin = std::clamp(kind.dependent, kind.first, end);
        const int active_end = std::max(begin, std::clamp(horizon_.node_count, kind.first, end));
        zero(kind.row, begin - kind.first);
        zero(kind.row + N * (active_end - kind.first), end - active_end);
      }
    }
  }

  // Seed eqs. (14) and (17) for one control u_j: S_q = dq_k/du_j, S_qd = dqd_k/du_j (the joint
  // velocity on velocity level) and S_qdd = dqdd_k/du_j (acceleration level), zero up to node j,
  // carried from node to node in locals and written straight into the limit rows (3d), so that
  // no block column is stored and read back. With grad, also seed eq. (16) for u_j's block of
  // grad f, summed with the trapezoidal weights of (4a). In a basis Z the same recursions carry
  // dq_k/dr_j = S_q Z from B_j Z on. Flattened: GCC had left Eigen's 4 x 4 copies of this loop as
  // calls, which took twice the time.
  template <int C>
  [[gnu::flatten]] void sweep_sensitivities(int j, const Directions<C>* Z, BasisX<C>* grad, BasisJacobian<C>& dg) const
  {
    using Dir = Directions<C>;
    using Coordinates = Eigen::Matrix<double, C, 1>;
    const double h = horizon_.h;
    const int n_nodes = horizon_.node_count;
    const int col = (j - first_free) * C;
    if (j >= n_nodes) {
      if (grad != nullptr) {
        grad->template segment<C>(col).setZero();
      }
      return;
    }
    // B_j times the directions: B_j itself for the controls.
    const auto input = [&](int k) -> Dir {
      if constexpr (C == N) {
        return B_[at(k)];
      } else {
        return B_[at(k)] * *Z;
      }
    };
    const auto [position_rows, velocity_rows, acceleration_rows] = row_kinds(j);
    // The block of `kind` at node k, if u_j's block column has it: S may be an expression.
    const auto put = [&](const RowKind& kind, int k, const auto& S) {
      if constexpr (num_inequality > 0) {
        if (k >= kind.dependent && k >= kind.first && k < kind.first + kind.count) {
          dg.template block<N, C>(kind.row + N * (k - kind.first), col) = S;
        }
      }
    };
    Coordinates g;
    if constexpr (C == N) {
      g = horizon_.weight(j) * lu_[at(j)];
    } else {
      g.noalias() = Z->transpose() * (horizon_.weight(j) * lu_[at(j)]);
    }
    Dir Sq = Dir::Zero();
    if constexpr (velocity_level) {
      // The acceleration at node m is a difference of S_qd at m - 1, m and m + 1 (one-sided at the
      // ends), so its row is written one node late, from the last three S_qd kept by k mod 3.
      const double inv_h = 1.0 / h;
      std::array<Dir, 3> Sqd;
      Sqd[at((j + 1) % 3)].setZero();  // node j - 2
      Sqd[at((j + 2) % 3)].setZero();  // node j - 1
      for (int k = j; k < n_nodes; ++k) {
        Dir& S = Sqd[at(k % 3)];
        if (k == j) {
          S = input(k);
        } else {
          S.noalias() = A_[at(k)] * Sq;
        }
        put(position_rows, k, Sq);
        put(velocity_rows, k, S);
        if (k == 1) {
          put(acceleration_rows, 0, (S - Sqd[at((k + 2) % 3)]) * inv_h);
        } else if (k > 1) {
          put(acceleration_rows, k - 1, (S - Sqd[at((k + 1) % 3)]) * (0.5 * inv_h));
        }
        if (grad != nullptr && k > j) {
          g.noalias() += horizon_.weight(k) * Sq.transpose() * lq_[at(k)];
        }
        Sq += h * S;  // seed eq. (14)
      }
      const int last = n_nodes - 1;
      const Dir& S_last = Sqd[at(last % 3)];
      if (last == 0) {
        put(acceleration_rows, last, Dir::Zero());
      } else {
        put(acceleration_rows, last, (S_last - Sqd[at((last + 2) % 3)]) * inv_h);
      }
    } else {
      Dir Sqd = Dir::Zero();
      Dir Sqdd;
      for (int k = j; k < n_nodes; ++k) {
        if (k == j) {
          Sqdd = input(k);
        } else {
          Sqdd.noalias() = A_[at(k)] * Sq;
          Sqdd.noalias() += Aqd_[at(k)] * Sqd;
        }
        put(position_rows, k, Sq);
        put(velocity_rows, k, Sqd);
        put(acceleration_rows, k, Sqdd);
        if (grad != nullptr && k > j) {
          g.noalias() += horizon_.weight(k) * Sq.transpose() * lq_[at(k)];
        }
        Sq = Sq + h * Sqd + (0.5 * h * h) * Sqdd;  // seed eq. (17c)
        Sqd += h * Sqdd;                           // seed eq. (17b)
      }
    }
    if (grad != nullptr) {
      grad->template segment<C>(col) = g;
    }
  }

  const Model& model_;
  Objective objective_;
  PkcSettings settings_;
  Horizon horizon_;
  ObjectiveGradient gradient_method_ = ObjectiveGradient::adjoint;

  struct Unused {};  // storage the velocity level does not need
  template <typename T>
  using AccelerationLevelOnly = std::conditional_t<velocity_level, Unused, T>;

  ChainEvaluation<N, M> eval_;
  Nodes<Vec> q_{};
  Nodes<Vec> qd_{};
  AccelerationLevelOnly<Nodes<Vec>> qdd_{};
  Nodes<double> l_{};
  Nodes<Vec> lq_{};
  Nodes<Vec> lu_{};
  Nodes<Mat> A_{};
  AccelerationLevelOnly<Nodes<Mat>> Aqd_{};
  Nodes<Mat> B_{};
};

}  // namespace pkc
