#pragma once
// The functions and derivatives of an NLP of the optim::SqpSolver interface at one point, with
// the calls that fill them: what tests and benchmarks hand a problem instead of six buffers.

#include "optim/types.hpp"

namespace pkc::test {

template <typename P>
struct NlpEvaluation {
  static constexpr int nx = P::num_variables;
  static constexpr int ne = P::num_equality;
  static constexpr int ni = P::num_inequality;

  double f = 0.0;
  optim::Vector<ne> c;
  optim::Vector<ni> g;
  optim::Vector<nx> grad;
  optim::Matrix<ne, nx> dc;
  optim::Matrix<ni, nx> dg;

  bool functions(P& problem, const optim::Vector<nx>& x) { return problem.evaluate_functions(x, f, c, g); }
  bool gradients(P& problem, const optim::Vector<nx>& x) { return problem.evaluate_gradients(x, grad, dc, dg); }
  bool one_pass(P& problem, const optim::Vector<nx>& x)
  {
    return problem.evaluate_functions_and_gradients(x, f, c, g, grad, dc, dg);
  }
};

}  // namespace pkc::test
