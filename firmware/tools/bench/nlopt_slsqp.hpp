#pragma once
// NLopt's SLSQP (Kraft's algorithm, the solver the seed's C++ implementation used) on any NLP of
// the optim::SqpSolver interface, with the same analytic gradients: the baseline the in-house SQP
// is measured against side by side. Benchmark-only; never part of the core. NLopt has one-sided
// rows only, so a two-sided row lower <= g <= upper becomes g - upper <= 0 and lower - g <= 0; an
// absent (infinite) side becomes the constant row -1 <= 0.

#include "optim/combined_evaluation.hpp"
#include "optim/inequality_bounds.hpp"
#include "optim/types.hpp"

#include <nlopt.hpp>

#include <cmath>
#include <memory>
#include <vector>

namespace pkc::bench {

struct SlsqpResult {
  bool ok = false;
  double objective = 0.0;
  int evaluations = 0;
  nlopt::result code = nlopt::FAILURE;
};

template <typename P>
class NloptSlsqp {
public:
  static constexpr int nx = P::num_variables;
  static constexpr int ne = P::num_equality;
  static constexpr int ni = P::num_inequality;
  static constexpr int rows = optim::HasInequalityBounds<P> ? 2 * ni : ni;  // one-sided rows for NLopt
  using X = optim::Vector<nx>;

  // Tolerances comparable to the in-house settings: relative change of f and x.
  SlsqpResult solve(P& problem, X& x, double ftol_rel = 1e-10, double xtol_rel = 1e-10, int max_evaluations = 500)
  {
    problem_ = &problem;
    evaluations_ = 0;
    valid_ = false;
    nlopt::opt opt(nlopt::LD_SLSQP, nx);
    X lower;
    X upper;
    problem.bounds(lower, upper);
    optim::inequality_bounds_of(problem, *g_lower_, *g_upper_);
    opt.set_lower_bounds(std::vector<double>(lower.data(), lower.data() + nx));
    opt.set_upper_bounds(std::vector<double>(upper.data(), upper.data() + nx));
    opt.set_min_objective(&NloptSlsqp::objective, this);
    if constexpr (ne > 0) {
      opt.add_equality_mconstraint(&NloptSlsqp::equality, this, std::vector<double>(ne, 1e-9));
    }
    if constexpr (ni > 0) {
      opt.add_inequality_mconstraint(&NloptSlsqp::inequality, this, std::vector<double>(rows, 1e-9));
    }
    opt.set_ftol_rel(ftol_rel);
    opt.set_xtol_rel(xtol_rel);
    opt.set_maxeval(max_evaluations);
    std::vector<double> xv(x.data(), x.data() + nx);
    SlsqpResult r;
    try {
      r.code = opt.optimize(xv, r.objective);
      r.ok = r.code > 0;
    } catch (const std::exception&) {
      r.ok = false;
    }
    for (int i = 0; i < nx; ++i) {
      x(i) = xv[static_cast<std::size_t>(i)];
    }
    r.evaluations = evaluations_;
    return r;
  }

private:
  // NLopt asks for f and each constraint set separately at the same x; one rollout serves all.
  void ensure(const double* x, bool gradients)
  {
    const Eigen::Map<const X> xm(x);
    if (valid_ && xm == x_ && (!gradients || has_gradients_)) {
      return;
    }
    x_ = xm;
    ++evaluations_;
    if (!gradients) {
      problem_->evaluate_functions(x_, f_, *c_, *g_);
    } else if constexpr (optim::HasCombinedEvaluation<P>) {
      problem_->evaluate_functions_and_gradients(x_, f_, *c_, *g_, grad_, *dc_, *dg_);
    } else {
      problem_->evaluate_functions(x_, f_, *c_, *g_);
      problem_->evaluate_gradients(x_, grad_, *dc_, *dg_);
    }
    has_gradients_ = gradients;
    valid_ = true;
  }

  static double objective(unsigned, const double* x, double* grad, void* self)
  {
    auto* s = static_cast<NloptSlsqp*>(self);
    s->ensure(x, grad != nullptr);
    if (grad != nullptr) {
      Eigen::Map<X> g(grad);
      g = s->grad_;
    }
    return s->f_;
  }

  static void equality(unsigned, double* result, unsigned, const double* x, double* grad, void* self)
  {
    auto* s = static_cast<NloptSlsqp*>(self);
    s->ensure(x, grad != nullptr);
    Eigen::Map<optim::Vector<ne>> values(result);
    values = *s->c_;
    if (grad != nullptr) {  // NLopt wants row-major m x n
      Eigen::Map<Eigen::Matrix<double, ne, nx, Eigen::RowMajor>> jac(grad);
      jac = *s->dc_;
    }
  }

  static void inequality(unsigned, double* result, unsigned, const double* x, double* grad, void* self)
  {
    auto* s = static_cast<NloptSlsqp*>(self);
    s->ensure(x, grad != nullptr);
    if constexpr (!optim::HasInequalityBounds<P>) {
      Eigen::Map<optim::Vector<ni>> values(result);
      values = *s->g_;
      if (grad != nullptr) {
        Eigen::Map<Eigen::Matrix<double, ni, nx, Eigen::RowMajor>> jac(grad);
        jac = *s->dg_;
      }
    } else {
      Eigen::Map<optim::Vector<rows>> values(result);
      Eigen::Map<Eigen::Matrix<double, rows, nx, Eigen::RowMajor>> jac(grad);
      for (int i = 0; i < ni; ++i) {
        const double hi = (*s->g_upper_)(i);
        const double lo = (*s->g_lower_)(i);
        values(i) = std::isfinite(hi) ? (*s->g_)(i) - hi : -1.0;
        values(ni + i) = std::isfinite(lo) ? lo - (*s->g_)(i) : -1.0;
        if (grad != nullptr) {
          jac.row(i) = s->dg_->row(i) * (std::isfinite(hi) ? 1.0 : 0.0);
          jac.row(ni + i) = s->dg_->row(i) * (std::isfinite(lo) ? -1.0 : 0.0);
        }
      }
    }
  }

  P* problem_ = nullptr;
  X x_;
  X grad_;
  double f_ = 0.0;
  bool valid_ = false;
  bool has_gradients_ = false;
  int evaluations_ = 0;
  std::unique_ptr<optim::Vector<ne>> c_ = std::make_unique<optim::Vector<ne>>();
  std::unique_ptr<optim::Vector<ni>> g_ = std::make_unique<optim::Vector<ni>>();
  std::unique_ptr<optim::Vector<ni>> g_lower_ = std::make_unique<optim::Vector<ni>>();
  std::unique_ptr<optim::Vector<ni>> g_upper_ = std::make_unique<optim::Vector<ni>>();
  std::unique_ptr<optim::Matrix<ne, nx>> dc_ = std::make_unique<optim::Matrix<ne, nx>>();
  std::unique_ptr<optim::Matrix<ni, nx>> dg_ = std::make_unique<optim::Matrix<ni, nx>>();
};

}  // namespace pkc::bench
