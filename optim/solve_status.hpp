#pragma once
// Outcome of an SQP solve or of one budgeted slice of it.

namespace pkc::optim {

enum class SolveStatus {
  converged,           // scaled KKT residuals below the tolerances of SqpSettings
  iteration_limit,     // SqpSettings::max_iterations SQP iterations done without converging
  budget_reached,      // SqpSettings::max_evaluations function evaluations used up
  infeasible,          // the linearised constraints stay inconsistent even after relaxation
  qp_iteration_limit,  // the QP subproblem used up its iteration budget, also in relaxed form
  line_search_failed,  // no step length gave sufficient decrease of the merit function
  non_finite,          // the problem could not be evaluated (or returned NaN/Inf) where it must
  running,             // step() used its slice of iterations; call step() again to continue
  not_started,         // no start() yet: there is no iterate, and step() does nothing
};

}  // namespace pkc::optim
