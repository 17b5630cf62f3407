#pragma once
// Central-difference reference for analytic derivatives (step 1e-6, as the seed's check).

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace pkc::test {

inline constexpr double kGradientCheckStep = 1e-6;

// Relative error |a - b|_inf / max(|b|_inf, floor): the floor keeps near-zero derivatives from
// turning round-off into a large relative figure.
template <typename A, typename B>
double relative_error(const Eigen::MatrixBase<A>& analytic, const Eigen::MatrixBase<B>& reference,
                      double floor = 1.0)
{
  const double scale = std::max(reference.template lpNorm<Eigen::Infinity>(), floor);
  return (analytic - reference).template lpNorm<Eigen::Infinity>() / scale;
}

// The largest relative_error of consecutive row blocks (block_rows[i] rows each: one limit kind,
// one kind of defect), each block against its own largest reference entry. Against the whole
// matrix, a block whose entries are a hundred times smaller than the largest (position rows next
// to acceleration rows) would be held, relative to its own size, only to a hundred times the bound.
// Empty blocks are skipped; block rows that do not add up to the matrix's give infinity, a failed
// check rather than rows left unchecked.
template <typename A, typename B, std::size_t blocks>
double relative_error_per_block(const Eigen::MatrixBase<A>& analytic, const Eigen::MatrixBase<B>& reference,
                                const std::array<int, blocks>& block_rows, double floor = 1.0)
{
  constexpr double mismatch = std::numeric_limits<double>::infinity();
  if (analytic.rows() != reference.rows()) {
    return mismatch;
  }
  double worst = 0.0;
  Eigen::Index row = 0;
  for (const int rows : block_rows) {
    if (rows < 0 || row + rows > reference.rows()) {
      return mismatch;
    }
    if (rows > 0) {
      worst = std::max(worst, relative_error(analytic.middleRows(row, rows), reference.middleRows(row, rows), floor));
    }
    row += rows;
  }
  return row == reference.rows() ? worst : mismatch;
}

// Jacobian of f: R^n -> R^m at x by central differences; f(x, out) writes m values.
template <int m, int n, typename F>
Eigen::Matrix<double, m, n> central_difference_jacobian(F&& f, const Eigen::Matrix<double, n, 1>& x,
                                                        double step = kGradientCheckStep)
{
  Eigen::Matrix<double, m, n> jac;
  Eigen::Matrix<double, m, 1> f_plus;
  Eigen::Matrix<double, m, 1> f_minus;
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, n, 1> xp = x;
    Eigen::Matrix<double, n, 1> xm = x;
    xp(i) += step;
    xm(i) -= step;
    f(xp, f_plus);
    f(xm, f_minus);
    jac.col(i) = (f_plus - f_minus) / (2.0 * step);
  }
  return jac;
}

// Gradient of a scalar function by central differences.
template <int n, typename F>
Eigen::Matrix<double, n, 1> central_difference_gradient(F&& f, const Eigen::Matrix<double, n, 1>& x,
                                                        double step = kGradientCheckStep)
{
  Eigen::Matrix<double, n, 1> g;
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, n, 1> xp = x;
    Eigen::Matrix<double, n, 1> xm = x;
    xp(i) += step;
    xm(i) -= step;
    g(i) = (f(xp) - f(xm)) / (2.0 * step);
  }
  return g;
}

}  // namespace pkc::test
