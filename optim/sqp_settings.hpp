#pragma once
// Tolerances and limits of SqpSolver. All residuals are measured in the infinity norm.

namespace pkc::optim {

struct SqpSettings {
  int max_iterations = 200;
  // Work budget: function evaluations (line-search trials included) over the whole solve.
  int max_evaluations = 2000;

  // Converged when all three hold at an iterate x with the QP multipliers (lambda, mu, z):
  //   |grad f + dc^T lambda + dg^T mu + z|  <=  stationarity_tolerance * max(1, |grad f|)
  //   max(|c|, max(g, 0), bound violation)  <=  feasibility_tolerance
  //   max(|mu_i g_i|, |z_j (x_j - bound_j)|) <=  complementarity_tolerance * max(1, |f|)
  double stationarity_tolerance = 1e-9;
  double feasibility_tolerance = 1e-9;
  double complementarity_tolerance = 1e-9;
  // When the iterate can no longer move in floating point (projected QP step below
  // step_tolerance * max(1, |x|), or predicted change of f below 10 eps max(1, |f|)), 1e3 times
  // the three tolerances suffice; beyond that the solve ends in line_search_failed after one
  // Hessian reset.
  double step_tolerance = 1e-13;

  double armijo = 1e-4;           // sufficient-decrease constant of both line searches
  double wolfe_curvature = 0.9;   // strong Wolfe curvature constant (unconstrained problems)
  double min_step_length = 1e-12;
  int max_line_search_trials = 40;
  bool second_order_correction = true;  // Maratos-effect safeguard

  // Relaxation of inconsistent QPs (Kraft's SLSQP): constraints scaled by (1 - delta),
  // delta in [0, 1], penalised by elastic_penalty * delta^2 / 2.
  double elastic_penalty = 1e6;
  // delta above this means the linearisation cannot reduce the violation: locally infeasible.
  double infeasible_delta = 1.0 - 1e-7;

  int qp_max_iterations_factor = 4;  // QP iterations allowed per constraint row and bound

  // Problems without constraints or finite bounds: 0 keeps the dense BFGS model (O(n^2) per
  // iteration); m > 0 uses L-BFGS with the newest m pairs (O(m n), Ipopt's
  // limited_memory_max_history), for large n where the dense update dominates the iteration.
  static constexpr int max_limited_memory_history = 16;
  int limited_memory_history = 0;
};

}  // namespace pkc::optim
