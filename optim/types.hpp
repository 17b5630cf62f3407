#pragma once
// Fixed-size vector and matrix aliases of the optimisation layer; zero sizes are legal
// (a problem without equality constraints has a Vector<0> of constraint values).

#include <Eigen/Core>

namespace pkc::optim {

template <int n>
using Vector = Eigen::Matrix<double, n, 1>;

// Row-major would make row access contiguous, but Eigen forbids row-major column vectors and
// the QP reads Jacobians column by column (matrix-vector products), so column-major it is.
template <int rows, int cols>
using Matrix = Eigen::Matrix<double, rows, cols>;

}  // namespace pkc::optim
