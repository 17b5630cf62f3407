#pragma once
// Functions and derivatives in one call. A problem whose derivative pass recomputes its
// functions anyway (a shooting rollout with sensitivities simulates the same trajectory) may
// provide
//   bool evaluate_functions_and_gradients(const Vector<nx>& x, double& f, Vector<ne>& c,
//                                         Vector<ni>& g, Vector<nx>& grad_f,
//                                         Matrix<ne, nx>& dc, Matrix<ni, nx>& dg);
// with the values of evaluate_functions and the derivatives of evaluate_gradients at x. Where
// a solver needs both at one point (the start, every trial of a Wolfe line search) it then pays
// one pass instead of two.

#include "optim/types.hpp"

#include <concepts>

namespace pkc::optim {

template <typename P>
concept HasCombinedEvaluation =
    requires(P& p, const Vector<P::num_variables>& x, double& f, Vector<P::num_equality>& c,
             Vector<P::num_inequality>& g, Vector<P::num_variables>& grad_f,
             Matrix<P::num_equality, P::num_variables>& dc, Matrix<P::num_inequality, P::num_variables>& dg) {
      { p.evaluate_functions_and_gradients(x, f, c, g, grad_f, dc, dg) } -> std::same_as<bool>;
    };

}  // namespace pkc::optim
