#pragma once
// A shooting problem in nullspace coordinates: the control of every free node is u_k = Z r_k,
// with Z an orthonormal basis (N x R, R = N - M) of the nullspace at the horizon's initial state,
// so that the SQP has R variables per node instead of N (the Panda: 1 instead of 7). The dynamics
// apply N(q_k) u_k as before, and l_u = |Z r|^2 / 2 = |r|^2 / 2. Where u enters the cost only
// through l_u and the dynamics only through N(q) u (the objectives of this project, with an exact
// projector), the part of u outside null(J) only costs l_u, so the joint-space optimum has none;
// along the horizon null(J(q_k)) turns away from Z only as far as the arm moves. This problem is
// the joint-space one restricted to u_k in range(Z): a slightly larger optimum, for a QP with R/N
// the variables and a BFGS model (R/N)^2 the size (measured in benchmark B3).
//
// An NLP of the optim::SqpSolver interface around `Inner` (a ShootingProblem: controls only, no
// bounds on them, limit rows two-sided): values pass through; the derivatives are the inner
// problem's with respect to the coordinates, whose sensitivity sweep carries Z's R columns per
// control instead of N (ShootingProblem::evaluate_gradients_in_basis).

#include "optim/types.hpp"

#include <Eigen/Core>

#include <limits>

namespace pkc {

template <typename Inner, int R>
class NullspaceBasisProblem {
public:
  static constexpr int N = Inner::N;
  static constexpr int nodes = Inner::num_variables / N;
  static_assert(Inner::num_variables == nodes * N, "the inner variables are N per node");
  static_assert(Inner::num_equality == 0, "a shooting problem has no equality constraints");
  static_assert(R > 0 && R < N, "a nullspace basis has 1..N-1 columns");
  static constexpr int num_variables = nodes * R;
  static constexpr int num_equality = 0;
  static constexpr int num_inequality = Inner::num_inequality;

  using Basis = Eigen::Matrix<double, N, R>;
  using X = optim::Vector<num_variables>;
  using InnerX = typename Inner::X;

  explicit NullspaceBasisProblem(Inner& inner) : inner_(inner) {}

  void set_basis(const Basis& basis) { basis_ = basis; }
  [[nodiscard]] const Basis& basis() const { return basis_; }
  [[nodiscard]] Inner& inner() { return inner_; }

  // u_k = Z r_k for every node.
  void to_controls(const X& r, InnerX& u) const
  {
    for (int k = 0; k < nodes; ++k) {
      u.template segment<N>(k * N).noalias() = basis_ * r.template segment<R>(k * R);
    }
  }

  // r_k = Z^T u_k: the coordinates of u_k's part in range(Z).
  void to_coordinates(const InnerX& u, X& r) const
  {
    for (int k = 0; k < nodes; ++k) {
      r.template segment<R>(k * R).noalias() = basis_.transpose() * u.template segment<N>(k * N);
    }
  }

  void bounds(X& lower, X& upper) const
  {
    lower.setConstant(-std::numeric_limits<double>::infinity());
    upper.setConstant(std::numeric_limits<double>::infinity());
  }

  void inequality_bounds(optim::Vector<num_inequality>& lower, optim::Vector<num_inequality>& upper) const
  {
    inner_.inequality_bounds(lower, upper);
  }

  bool evaluate_functions(const X& r, double& f, optim::Vector<0>& c, optim::Vector<num_inequality>& g)
  {
    to_controls(r, u_);
    return inner_.evaluate_functions(u_, f, c, g);
  }

  bool evaluate_gradients(const X& r, X& grad_f, optim::Matrix<0, num_variables>&,
                          optim::Matrix<num_inequality, num_variables>& dg)
  {
    to_controls(r, u_);
    return inner_.evaluate_gradients_in_basis(u_, basis_, grad_f, dg);
  }

  bool evaluate_functions_and_gradients(const X& r, double& f, optim::Vector<0>&, optim::Vector<num_inequality>& g,
                                        X& grad_f, optim::Matrix<0, num_variables>&,
                                        optim::Matrix<num_inequality, num_variables>& dg)
  {
    to_controls(r, u_);
    return inner_.evaluate_functions_and_gradients_in_basis(u_, basis_, f, g, grad_f, dg);
  }

private:
  Inner& inner_;
  Basis basis_ = Basis::Zero();
  InnerX u_ = InnerX::Zero();
};

}  // namespace pkc
