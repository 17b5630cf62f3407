#pragma once
// An orthonormal basis Z (N x R) of the nullspace of J from its projector N = I - J# J (rank
// R = N - M): Gram–Schmidt on the projector's columns, each time the column with the largest
// remainder, so that the basis is well conditioned and the same for the same projector, bit for
// bit. N Z = Z and J Z = 0 up to the projector's accuracy; with a damped inverse
// (pseudo_inverse.hpp) N is not exactly a projector, and J Z is small instead of zero. Of an
// exact projector's columns, after c picks the remainders' squared norms sum to R - c, so the
// largest is at least (R - c) / N: a remainder well below that means the projector has a lower
// rank, and the basis is refused.
//
// Gram–Schmidt with pivoting picks its columns anew at every state: at the next horizon's start
// it may pick another column, or the same with the other sign, and return a basis of nearly the
// same nullspace turned within it. align_nullspace_basis turns it back towards the previous one.

#include <Eigen/Core>
#include <Eigen/SVD>

#include <cmath>

namespace pkc {

template <int R, int N>
[[nodiscard]] bool nullspace_basis(const Eigen::Matrix<double, N, N>& projector, Eigen::Matrix<double, N, R>& basis)
{
  static_assert(R > 0 && R < N, "a redundant chain has a nullspace of dimension 1..N-1");
  Eigen::Matrix<double, N, N> rest = projector;
  for (int c = 0; c < R; ++c) {
    int pick = 0;
    double largest = -1.0;
    for (int j = 0; j < N; ++j) {
      const double norm = rest.col(j).squaredNorm();
      if (norm > largest) {
        largest = norm;
        pick = j;
      }
    }
    if (!(largest > 0.5 * (R - c) / N) || !std::isfinite(largest)) {
      return false;
    }
    basis.col(c) = rest.col(pick) / std::sqrt(largest);
    for (int j = 0; j < N; ++j) {
      rest.col(j) -= basis.col(c).dot(rest.col(j)) * basis.col(c);
    }
  }
  return true;
}

// Turns `basis` within its span to the orthonormal basis of that span closest to `previous`
// (orthogonal Procrustes: with basis^T previous = U S V^T, W = U V^T minimises
// |basis W - previous|_F). Consecutive bases then differ only as far as the nullspace itself
// turns, so coordinates in them, and a quasi-Newton model of a cost in those coordinates, carry
// over from one horizon to the next. For R = 1, W is the sign of basis^T previous.
template <int R, int N>
void align_nullspace_basis(const Eigen::Matrix<double, N, R>& previous, Eigen::Matrix<double, N, R>& basis)
{
  if constexpr (R == 1) {
    if (basis.col(0).dot(previous.col(0)) < 0.0) {
      basis = -basis;
    }
    return;
  }
  using Square = Eigen::Matrix<double, R, R>;
  const Square overlap = basis.transpose() * previous;
  const Eigen::JacobiSVD<Square, Eigen::NoQRPreconditioner> svd(overlap, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Square turn = svd.matrixU() * svd.matrixV().transpose();
  basis = (basis * turn).eval();
}

}  // namespace pkc
