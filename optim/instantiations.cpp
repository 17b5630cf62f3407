// Explicit instantiations of the SQP, so that the core-strict and Cortex-M7 builds compile every
// member under the core's rules (no heap, exceptions or RTTI), at the Panda MPC size.

#include "optim/sqp_solver.hpp"

namespace pkc::optim {

// Euclidean projection onto a polyhedron: min 1/2 |x - target|^2  s.t.  A x <= b,
// E x = e, lower <= x <= upper. A genuine NLP whose data the caller fills in.
template <int nx, int ne, int ni>
struct PolyhedralProjection {
  static constexpr int num_variables = nx;
  static constexpr int num_equality = ne;
  static constexpr int num_inequality = ni;
  Vector<nx> target;
  Matrix<ne, nx> E;
  Vector<ne> e;
  Matrix<ni, nx> A;
  Vector<ni> b;
  Vector<nx> lower;
  Vector<nx> upper;

  void bounds(Vector<nx>& l, Vector<nx>& u) const
  {
    l = lower;
    u = upper;
  }
  bool evaluate_functions(const Vector<nx>& x, double& f, Vector<ne>& c, Vector<ni>& g)
  {
    f = 0.5 * (x - target).squaredNorm();
    c = -e;
    g = -b;
    for (int k = 0; k < nx; ++k) {
      for (int i = 0; i < ne; ++i) {
        c(i) += E(i, k) * x(k);
      }
      for (int i = 0; i < ni; ++i) {
        g(i) += A(i, k) * x(k);
      }
    }
    return true;
  }
  bool evaluate_gradients(const Vector<nx>& x, Vector<nx>& grad_f, Matrix<ne, nx>& dc, Matrix<ni, nx>& dg)
  {
    grad_f = x - target;
    dc = E;
    dg = A;
    return true;
  }
};

// The Panda MPC size of the issue (105 variables, 630 inequality rows), a 7-joint problem with
// equalities, and an unconstrained one (the limited-memory path) of the B1 global-horizon size.
template class SqpSolver<PolyhedralProjection<105, 0, 630>>;
template class SqpSolver<PolyhedralProjection<7, 3, 14>>;
template class SqpSolver<PolyhedralProjection<204, 0, 0>>;

}  // namespace pkc::optim
