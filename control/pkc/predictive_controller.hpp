#pragma once
// The Predictive Kinematics Controller in MPC mode (seed Sec. III, IV-E): every MPC period it
// solves the shooting problem over the receding horizon T_PKC = (K - 1) h_PKC with the in-house
// SQP, starting from a predicted initial state, with the first control fixed to the one applied
// last (continuity constraint), initialised from the ASC solution or from the previous plan
// shifted to the new start (one node per MPC period of h_PKC; more after a failed cycle). The solve runs in bounded slices (step) so an executive can schedule it.

#include "control/ik/nullspace_basis.hpp"
#include "control/pkc/nullspace_basis_problem.hpp"
#include "control/pkc/nullspace_plan.hpp"
#include "control/pkc/shooting_problem.hpp"
#include "optim/sqp_solver.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace pkc {

enum class InitialGuess {
  asc,              // ASC rollout u_k = -k_asc grad_q l(q_k) along the horizon (the seed's choice)
  shifted_previous, // previous solution shifted by the nodes between the two starts, last node repeated
  best_of_both,     // whichever of the two has the lower objective
};

struct PredictiveControllerSettings {
  InitialGuess initial_guess = InitialGuess::shifted_previous;
  double asc_gain = 50.0;      // k of the ASC law used for the initial guess
  bool keep_hessian = true;    // warm-start the SQP (BFGS Hessian and active set) across horizons
  optim::SqpSettings sqp{};
};

enum class PlannerStatus { idle, running, done, failed };

// The SQP's variables: the N joint-space components of every control (the seed's), or their
// R = N - M coordinates in a nullspace basis at the horizon's start (nullspace_basis_problem.hpp).
enum class ControlCoordinates { joint_space, nullspace_basis };

template <typename Model, int K, IkLevel Level, LimitRows Limits, typename Objective,
          ControlCoordinates Coordinates = ControlCoordinates::joint_space>
class PredictiveController {
public:
  using Problem = ShootingProblem<Model, K, Level, Limits, true, Objective>;
  static constexpr int N = Model::dof;
  static constexpr int M = Model::task_dim;
  static constexpr bool in_nullspace_basis = Coordinates == ControlCoordinates::nullspace_basis;
  using Vec = Eigen::Matrix<double, N, 1>;
  using X = typename Problem::X;
  using Plan = NullspacePlan<N, K>;
  using Nlp = std::conditional_t<in_nullspace_basis, NullspaceBasisProblem<Problem, N - M>, Problem>;

  PredictiveController(const Model& model, const Objective& objective, const PkcSettings& pkc,
                       const PredictiveControllerSettings& settings)
      : model_(model), pkc_(pkc), settings_(settings), problem_(model, objective, pkc), coordinates_(problem_),
        solver_(settings.sqp)
  {
  }
  // The nullspace coordinates refer to this object's problem_: a copy would solve the original's.
  PredictiveController(const PredictiveController&) = delete;
  PredictiveController& operator=(const PredictiveController&) = delete;

  // Starts the solve of the horizon beginning at t0 from the predicted state (q0, qd0), with u_applied
  // the control in force at t0 (it becomes u_1 of the new horizon).
  void begin(const StraightLineTrajectory<M>& trajectory, double t0, const Vec& q0, const Vec& qd0, const Vec& u_applied)
  {
    auto& hz = problem_.horizon();
    hz.t0 = t0;
    hz.q_initial = q0;
    hz.qd_initial = qd0;
    hz.u_previous = u_applied;
    hz.sample(trajectory);
    solve_started_ = false;
    if constexpr (in_nullspace_basis) {
      if (!set_nullspace_basis(q0)) {
        status_ = PlannerStatus::failed;
        return;
      }
    }
    choose_initial_guess();
    if constexpr (in_nullspace_basis) {
      coordinates_.to_coordinates(x0_, nlp_x0_);
    } else {
      nlp_x0_ = x0_;
    }
    solve_started_ = true;
    if (settings_.keep_hessian && has_previous_) {
      solver_.start_warm(nlp(), nlp_x0_);
    } else {
      solver_.start(nlp(), nlp_x0_);
    }
    status_ = solver_.status() == optim::SolveStatus::running ? PlannerStatus::running : PlannerStatus::failed;
  }

  // Runs up to `iterations` SQP iterations. On completion the plan is the best iterate (the last
  // one if converged, else the best feasible one seen); a solve without a feasible iterate fails.
  PlannerStatus step(int iterations)
  {
    if (status_ != PlannerStatus::running) {
      return status_;
    }
    const optim::SolveStatus s = solver_.step(nlp(), iterations);
    if (s == optim::SolveStatus::running) {
      return status_;
    }
    const typename Nlp::X* x = nullptr;
    if (s == optim::SolveStatus::converged) {
      x = &solver_.x();
    } else if (solver_.report().has_feasible_iterate) {
      x = &solver_.best_feasible_x();
    }
    if (x == nullptr) {
      status_ = PlannerStatus::failed;
      return status_;
    }
    if constexpr (in_nullspace_basis) {
      coordinates_.to_controls(*x, solution_);
    } else {
      solution_ = *x;
    }
    solution_t0_ = problem_.horizon().t0;
    has_previous_ = true;
    publish(solution_);
    status_ = PlannerStatus::done;
    return status_;
  }

  // Solves the whole horizon in one call.
  PlannerStatus solve(const StraightLineTrajectory<M>& trajectory, double t0, const Vec& q0, const Vec& qd0,
                      const Vec& u_applied)
  {
    begin(trajectory, t0, q0, qd0, u_applied);
    while (status_ == PlannerStatus::running) {
      step(1);
    }
    return status_;
  }

  [[nodiscard]] const Plan& plan() const { return plan_; }
  [[nodiscard]] PlannerStatus status() const { return status_; }
  // The status and counters of this horizon's solve; not_started and zeros when the horizon
  // failed before its solve started (no nullspace basis at q0).
  [[nodiscard]] optim::SolveStatus solver_status() const
  {
    return solve_started_ ? solver_.status() : optim::SolveStatus::not_started;
  }
  [[nodiscard]] const optim::SqpReport& report() const { return solve_started_ ? solver_.report() : no_solve_; }
  [[nodiscard]] const Problem& problem() const { return problem_; }
  // The basis Z of this horizon's coordinates, u_k = Z r_k.
  [[nodiscard]] const auto& basis() const
    requires in_nullspace_basis
  {
    return coordinates_.basis();
  }
  [[nodiscard]] InitialGuess guess_used() const { return guess_used_; }
  [[nodiscard]] const X& initial_guess() const { return x0_; }
  void reset() { has_previous_ = false; }

private:
  static constexpr auto at(int k) { return static_cast<std::size_t>(k); }

  struct JointSpace {  // no coordinates to keep: the NLP is the shooting problem itself
    explicit JointSpace(Problem&) {}
  };

  Nlp& nlp()
  {
    if constexpr (in_nullspace_basis) {
      return coordinates_;
    } else {
      return problem_;
    }
  }

  // The basis of this horizon: the nullspace at its initial state q0.
  bool set_nullspace_basis(const Vec& q0)
    requires in_nullspace_basis
  {
    if (evaluate_chain(model_, q0, pkc_.pseudo_inverse, Derivatives::none, eval_) == PseudoInverseStatus::singular) {
      return false;
    }
    typename Nlp::Basis basis;
    if (!nullspace_basis<N - M>(eval_.pinv.nullspace, basis)) {
      return false;
    }
    // The kept BFGS model and the shifted guess are in the previous horizon's coordinates.
    if (has_previous_) {
      align_nullspace_basis(coordinates_.basis(), basis);
    }
    coordinates_.set_basis(basis);
    return true;
  }

  // ASC rollout: u_k = -k_asc dl/dq (q_k) (with u_1 the fixed previous control).
  void asc_guess(X& x)
  {
    const auto& hz = problem_.horizon();
    Vec q = hz.q_initial;
    Vec qd = hz.qd_initial;
    x.setZero();
    for (int k = 0; k < K; ++k) {
      if (evaluate_chain(model_, q, pkc_.pseudo_inverse, Derivatives::first_order, eval_) ==
          PseudoInverseStatus::singular) {
        return;  // the rest of the guess stays u = 0 (RMRC)
      }
      Vec grad_q;
      Vec grad_u;
      problem_.objective()(model_, eval_, Vec::Zero().eval(), hz.t0 + k * hz.h, &grad_q, &grad_u);
      const Vec u = k == 0 ? hz.u_previous : Vec(-settings_.asc_gain * grad_q);
      if (k >= 1) {
        x.template segment<N>((k - 1) * N) = u;
      }
      const auto& ref = hz.reference[at(k)];
      if constexpr (Level == IkLevel::velocity) {
        q += hz.h * velocity_ik(eval_, ref, u, pkc_.gains);
      } else {
        const Vec qdd = acceleration_ik(eval_, qd, ref, u, pkc_.gains);
        q += hz.h * qd + 0.5 * hz.h * hz.h * qdd;
        qd += hz.h * qdd;
      }
    }
  }

  // Nodes from the start of the last solution's horizon to this one's: 1 when the MPC period is
  // h_PKC and every cycle solved, more after a failed one.
  [[nodiscard]] int nodes_since_solution() const
  {
    const auto& hz = problem_.horizon();
    return static_cast<int>(std::lround((hz.t0 - solution_t0_) / hz.h));
  }

  // Whether the last solution still covers part of this horizon beyond its first control.
  [[nodiscard]] bool can_shift() const
  {
    const int s = nodes_since_solution();
    return has_previous_ && s >= 0 && s < K - 1;
  }

  // The last solution (u_2..u_K of its horizon) shifted to this horizon: its node k + s becomes
  // node k, s = nodes_since_solution(), the last node repeated.
  void shifted_guess(X& x) const
  {
    const int s = nodes_since_solution();
    for (int k = 1; k < K; ++k) {
      const int old_node = k + s < K ? k + s : K - 1;
      x.template segment<N>((k - 1) * N) = solution_.template segment<N>((old_node - 1) * N);
    }
  }

  double guess_objective(const X& x)
  {
    double f = 0.0;
    optim::Vector<0> c;
    if (!problem_.evaluate_functions(x, f, c, g_scratch_)) {
      return std::numeric_limits<double>::infinity();
    }
    return f;
  }

  // In nullspace coordinates a guess is the projection Z Z^T u of its controls: the start the SQP
  // gets, and what best_of_both compares.
  void into_coordinates(X& x)
  {
    if constexpr (in_nullspace_basis) {
      coordinates_.to_coordinates(x, nlp_x0_);
      coordinates_.to_controls(nlp_x0_, x);
    }
  }

  void choose_initial_guess()
  {
    const InitialGuess wanted = can_shift() ? settings_.initial_guess : InitialGuess::asc;
    if (wanted == InitialGuess::shifted_previous) {
      shifted_guess(x0_);
      into_coordinates(x0_);
      guess_used_ = InitialGuess::shifted_previous;
      return;
    }
    asc_guess(x0_);
    into_coordinates(x0_);
    guess_used_ = InitialGuess::asc;
    if (wanted == InitialGuess::best_of_both) {
      shifted_guess(x_alt_);
      into_coordinates(x_alt_);
      if (guess_objective(x_alt_) < guess_objective(x0_)) {
        x0_ = x_alt_;
        guess_used_ = InitialGuess::shifted_previous;
      }
    }
  }

  void publish(const X& x)
  {
    const auto& hz = problem_.horizon();
    plan_.start_ns = static_cast<std::int64_t>(std::llround(hz.t0 * 1e9));
    plan_.node_spacing_ns = static_cast<std::int64_t>(std::llround(hz.h * 1e9));
    plan_.node_count = K;
    ++plan_.sequence;
    plan_.u[0] = hz.u_previous;
    for (int k = 1; k < K; ++k) {
      plan_.u[at(k)] = x.template segment<N>((k - 1) * N);
    }
  }

  const Model& model_;
  PkcSettings pkc_;
  PredictiveControllerSettings settings_;
  Problem problem_;
  std::conditional_t<in_nullspace_basis, Nlp, JointSpace> coordinates_;
  optim::SqpSolver<Nlp> solver_;
  X x0_ = X::Zero();
  typename Nlp::X nlp_x0_ = Nlp::X::Zero();  // x0_ in the SQP's variables
  X x_alt_ = X::Zero();
  X solution_ = X::Zero();
  double solution_t0_ = 0.0;  // start of the horizon solution_ was solved for
  optim::Vector<Problem::num_inequality> g_scratch_;
  ChainEvaluation<N, M> eval_;
  Plan plan_{};
  bool has_previous_ = false;
  PlannerStatus status_ = PlannerStatus::idle;
  bool solve_started_ = false;
  static constexpr optim::SqpReport no_solve_{};
  InitialGuess guess_used_ = InitialGuess::asc;
};

}  // namespace pkc
