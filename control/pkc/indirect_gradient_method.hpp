#pragma once
// The indirect gradient method of the PKC (seed Sec. III-C, after its ref. [7]): the nullspace
// controls u_0..u_{K-1} are improved along dH/du by conjugate gradients. Each iteration is the
// seed's seven steps: Euler forward sweep of q (eq. 19 with 3c), Euler backward sweep of the
// costate lambda from lambda(T) = 0 (eq. 20), the termination test on the relative cost
// decrease, the search direction from dH/du (eq. 21) by Polak–Ribière+ conjugate gradients with
// restarts, an Armijo step and the update; optim::ConjugateGradient does steps 4 to 7.
//
// The cost is the one the shooting problem minimises: the trapezoidal sum (4a) over the forward
// Euler trajectory (12). The costate sweep carries the same quadrature weights w_k,
//   lambda_k = lambda_{k+1} + w_k l_q,k + h A_k^T lambda_{k+1},   lambda_{node_count} = 0,
//   g_k      = w_k l_u,k + h N_k^T lambda_{k+1}            (= h dH/du_k at interior nodes),
// which makes g the exact gradient of that discretised cost (the discrete adjoint), so the
// method and shooting share their optimum. On acceleration level the state is (q, qd), the
// forward sweep is the Newmark scheme (17b, 17c) and the backward sweep carries one costate for
// each (see evaluate_gradient). Unconstrained, as in the seed: no (3d) rows.
// Idle nodes (k >= node_count) have zero gradient and keep their controls.

#include "control/ik/differential_ik.hpp"
#include "control/pkc/pkc_horizon.hpp"
#include "optim/conjugate_gradient.hpp"
#include "optim/solve_status.hpp"
#include "optim/types.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>

namespace pkc {

template <typename Model, int K, IkLevel Level, typename Objective>
class IndirectGradientMethod {
public:
  static constexpr int N = Model::dof;
  static constexpr int M = Model::task_dim;
  static constexpr int num_variables = N * K;

  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Horizon = PkcHorizon<N, M, K>;
  using U = optim::Vector<num_variables>;

  // The forward and backward sweeps: the problem the conjugate gradients minimise.
  class Sweeps {
  public:
    static constexpr int num_variables = IndirectGradientMethod::num_variables;

    Sweeps(const Model& model, const Objective& objective, const PkcSettings& settings)
        : model_(model), objective_(objective), settings_(settings)
    {
    }

    // Steps 1-2: L(u) over the Euler trajectory.
    bool evaluate_value(const U& u, double& L) { return forward(u, Derivatives::none, L); }

    // Steps 2-3 and dH/du (eq. 21) at every node.
    bool evaluate_gradient(const U& u, double& L, U& grad)
    {
      if (!forward(u, Derivatives::first_order, L)) {
        return false;
      }
      const double h = horizon_.h;
      grad.setZero();
      Vec lambda = Vec::Zero();  // lambda_{k+1}; free final state: lambda(T) = 0
      Vec mu = Vec::Zero();      // costate of qd_{k+1} (acceleration level)
      for (int k = horizon_.node_count - 1; k >= 0; --k) {
        const double w = horizon_.weight(k);
        auto g = grad.template segment<N>(k * N);
        g = w * lu_[at(k)];
        if constexpr (Level == IkLevel::velocity) {
          g.noalias() += h * B_[at(k)].transpose() * lambda;  // seed eq. (21)
          Vec lambda_k = lambda + w * lq_[at(k)];
          lambda_k.noalias() += h * A_[at(k)].transpose() * lambda;  // seed eq. (20), Euler backwards
          lambda = lambda_k;
        } else {
          // Costates of the Newmark recursion (eqs. 17b, 17c) for the state (q, qd): with
          // nu = h^2/2 lambda + h mu, dH/du = l_u + B^T nu, lambda_k = l_q + lambda + A_q^T nu,
          // mu_k = mu + h lambda + A_qd^T nu.
          const Vec nu = (0.5 * h * h) * lambda + h * mu;
          g.noalias() += B_[at(k)].transpose() * nu;
          Vec lambda_k = lambda + w * lq_[at(k)];
          lambda_k.noalias() += A_[at(k)].transpose() * nu;
          Vec mu_k = mu + h * lambda;
          mu_k.noalias() += Aqd_[at(k)].transpose() * nu;
          lambda = lambda_k;
          mu = mu_k;
        }
        lambda_[at(k)] = lambda;
      }
      return grad.allFinite();
    }

    Horizon& horizon() { return horizon_; }
    const Horizon& horizon() const { return horizon_; }
    Objective& objective() { return objective_; }
    [[nodiscard]] const Vec& q(int k) const { return q_[at(k)]; }
    [[nodiscard]] const Vec& costate(int k) const { return lambda_[at(k)]; }

  private:
    // Seed eq. (19): forward Euler (12) on velocity level, the Newmark scheme (17b, 17c) on
    // acceleration level; with derivatives also A_k (A_qd,k), B_k = N_k and l_q, l_u.
    bool forward(const U& u_all, Derivatives derivatives, double& L)
    {
      const bool with_derivatives = derivatives == Derivatives::first_order;
      // Acceleration level needs dJ/dq for Jdot even without gradients.
      const Derivatives need = Level == IkLevel::velocity ? derivatives : Derivatives::first_order;
      const double h = horizon_.h;
      Vec q = horizon_.q_initial;
      Vec qd = horizon_.qd_initial;
      L = 0.0;
      for (int k = 0; k < K; ++k) {
        q_[at(k)] = q;
        if (k >= horizon_.node_count) {
          continue;
        }
        const Vec u = u_all.template segment<N>(k * N);
        if (evaluate_chain(model_, q, settings_.pseudo_inverse, need, eval_) == PseudoInverseStatus::singular) {
          return false;
        }
        const auto& ref = horizon_.reference[at(k)];
        const double t = horizon_.t0 + k * h;
        const double l = with_derivatives ? objective_(model_, eval_, u, t, &lq_[at(k)], &lu_[at(k)])
                                          : objective_(model_, eval_, u, t, nullptr, nullptr);
        L += horizon_.weight(k) * l;  // seed eq. (4a)
        if constexpr (Level == IkLevel::velocity) {
          if (with_derivatives) {
            velocity_ik_derivatives(eval_, ref, u, settings_.gains, A_[at(k)], B_[at(k)]);
          }
          q += h * velocity_ik(eval_, ref, u, settings_.gains);  // seed eq. (12)
        } else {
          if (with_derivatives) {
            acceleration_ik_derivatives(model_, eval_, qd, ref, u, settings_.gains, A_[at(k)], Aqd_[at(k)], B_[at(k)]);
          }
          const Vec qdd = acceleration_ik(eval_, qd, ref, u, settings_.gains);
          q += h * qd + (0.5 * h * h) * qdd;  // seed eq. (17c)
          qd += h * qdd;                      // seed eq. (17b)
        }
        if (!q.allFinite() || !qd.allFinite() || !std::isfinite(l)) {
          return false;
        }
      }
      return true;
    }

    template <typename T>
    using Nodes = std::array<T, static_cast<std::size_t>(K)>;
    static constexpr auto at(int k) { return static_cast<std::size_t>(k); }

    const Model& model_;
    Objective objective_;
    PkcSettings settings_;
    Horizon horizon_;
    ChainEvaluation<N, M> eval_;
    Nodes<Vec> q_{};
    Nodes<Vec> lambda_{};
    Nodes<Vec> lq_{};
    Nodes<Vec> lu_{};
    Nodes<Mat> A_{};
    Nodes<Mat> Aqd_{};
    Nodes<Mat> B_{};
  };

  IndirectGradientMethod(const Model& model, const Objective& objective, const PkcSettings& settings,
                         const optim::ConjugateGradientSettings& cg_settings)
      : sweeps_(model, objective, settings), cg_(cg_settings)
  {
  }

  Horizon& horizon() { return sweeps_.horizon(); }
  const Horizon& horizon() const { return sweeps_.horizon(); }
  Objective& objective() { return sweeps_.objective(); }

  // Step 1: the initial guess (the ASC controls, as in the seed, or any other).
  void start(const U& u0) { cg_.start(sweeps_, u0); }
  // Up to `iterations` iterations; running means "call again to continue".
  optim::SolveStatus step(int iterations) { return cg_.step(sweeps_, iterations); }
  optim::SolveStatus solve(const U& u0) { return cg_.solve(sweeps_, u0); }

  [[nodiscard]] const U& u() const { return cg_.x(); }
  [[nodiscard]] Vec control(const U& u, int k) const { return u.template segment<N>(k * N); }
  [[nodiscard]] double cost() const { return cg_.objective(); }
  [[nodiscard]] optim::SolveStatus status() const { return cg_.status(); }
  [[nodiscard]] const optim::ConjugateGradientReport& report() const { return cg_.report(); }

  // The discretised cost and its costate gradient at any u (for benchmarks and checks); the
  // trajectory q(k) and costates are those of the last sweep.
  bool cost_at(const U& u, double& L) { return sweeps_.evaluate_value(u, L); }
  bool gradient_at(const U& u, double& L, U& grad) { return sweeps_.evaluate_gradient(u, L, grad); }
  [[nodiscard]] const Vec& q(int k) const { return sweeps_.q(k); }
  [[nodiscard]] const Vec& costate(int k) const { return sweeps_.costate(k); }

private:
  Sweeps sweeps_;
  optim::ConjugateGradient<Sweeps> cg_;
};

}  // namespace pkc
