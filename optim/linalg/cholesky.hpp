#pragma once
// Dense Cholesky factorisation A = L L^T for fixed-size symmetric positive definite matrices.
// Written out as loops on purpose: Eigen's LLT/LDLT instantiate paths that reference malloc and
// __cxa_guard_acquire on arm-none-eabi at -O2, which the core must not.

#include <Eigen/Core>

#include <cmath>

namespace pkc::linalg {

// Overwrites the lower triangle of A with L; the strict upper triangle is left untouched.
// Returns false when a pivot is not positive (A not positive definite to working precision).
template <typename Derived>
[[nodiscard]] bool cholesky_factor(Eigen::MatrixBase<Derived>& A)
{
  const Eigen::Index n = A.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    double pivot = A(j, j);
    for (Eigen::Index k = 0; k < j; ++k) {
      pivot -= A(j, k) * A(j, k);
    }
    if (!(pivot > 0.0)) {
      return false;
    }
    const double l_jj = std::sqrt(pivot);
    A(j, j) = l_jj;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = A(i, j);
      for (Eigen::Index k = 0; k < j; ++k) {
        s -= A(i, k) * A(j, k);
      }
      A(i, j) = s / l_jj;
    }
  }
  return true;
}

// Solves (L L^T) X = B in place of B, with L from cholesky_factor. The right-hand sides advance
// together, row by row: each substitution step is then independent across the columns, where
// one column at a time is a single chain of dependent divisions (the pseudo-inverse and its
// derivatives solve with 6 x 7 right-hand sides several times per node). Per entry the
// operations and their order are those of a column-by-column solve.
template <typename DerivedL, typename DerivedB>
void cholesky_solve_in_place(const Eigen::MatrixBase<DerivedL>& L, Eigen::MatrixBase<DerivedB>& B)
{
  const Eigen::Index n = L.rows();
  const Eigen::Index m = B.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = 0; k < i; ++k) {
      const double l = L(i, k);
      for (Eigen::Index c = 0; c < m; ++c) {
        B(i, c) -= l * B(k, c);
      }
    }
    const double d = L(i, i);
    for (Eigen::Index c = 0; c < m; ++c) {
      B(i, c) /= d;
    }
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    for (Eigen::Index k = i + 1; k < n; ++k) {
      const double l = L(k, i);
      for (Eigen::Index c = 0; c < m; ++c) {
        B(i, c) -= l * B(k, c);
      }
    }
    const double d = L(i, i);
    for (Eigen::Index c = 0; c < m; ++c) {
      B(i, c) /= d;
    }
  }
}

// det(A) = prod(L_ii)^2, from the factor.
template <typename DerivedL>
[[nodiscard]] double cholesky_determinant(const Eigen::MatrixBase<DerivedL>& L)
{
  double d = 1.0;
  for (Eigen::Index i = 0; i < L.rows(); ++i) {
    d *= L(i, i);
  }
  return d * d;
}

// Writes L^{-T} (upper triangular) into the leading n x n block of J, n = L.rows(), from the
// factor of cholesky_factor: then J J^T = A^{-1}, the form the dual active-set QP works on.
template <typename DerivedL, typename DerivedJ>
void cholesky_inverse_transpose(const Eigen::MatrixBase<DerivedL>& L, Eigen::MatrixBase<DerivedJ>& J)
{
  const Eigen::Index n = L.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      J(j, i) = 0.0;
    }
    // Column j of L^{-1} by column-oriented forward substitution, stored as row j of J.
    J(j, j) = 1.0 / L(j, j);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = 0.0;
      for (Eigen::Index k = j; k < i; ++k) {
        s -= L(i, k) * J(j, k);
      }
      J(j, i) = s / L(i, i);
    }
  }
}

// Overwrites the symmetric positive definite A with Z = L^{-T} (upper triangular; A = L L^T,
// so Z Z^T = A^{-1}) without a second n x n buffer: L by cholesky_factor, then L^{-1} in place,
// column by column from the last, each column from its bottom entry up so that the entries of L
// still needed are not yet overwritten; then the transpose. False, A destroyed, when A is not
// positive definite to working precision.
template <typename Derived>
[[nodiscard]] bool cholesky_inverse_transpose_in_place(Eigen::MatrixBase<Derived>& A)
{
  if (!cholesky_factor(A)) {
    return false;
  }
  const Eigen::Index n = A.rows();
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double inv_jj = 1.0 / A(j, j);
    // (L^{-1})_ij = -(sum_{k=j+1..i} (L^{-1})_ik L_kj) / L_jj for i > j.
    for (Eigen::Index i = n - 1; i > j; --i) {
      double s = 0.0;
      for (Eigen::Index k = j + 1; k <= i; ++k) {
        s += A(i, k) * A(k, j);
      }
      A(i, j) = -s * inv_jj;
    }
    A(j, j) = inv_jj;
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      A(j, i) = A(i, j);
      A(i, j) = 0.0;
    }
  }
  return true;
}

}  // namespace pkc::linalg
