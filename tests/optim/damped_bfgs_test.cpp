// Powell's damping of the BFGS pair and the inverse Cholesky factor used by the QP.

#include "optim/linalg/cholesky.hpp"
#include "optim/quasi_newton/damped_bfgs.hpp"
#include "tests/optim/dense_bfgs.hpp"

#include <gtest/gtest.h>

namespace {

using namespace pkc::optim;

TEST(PowellDamping, KeepsYWhenTheCurvatureIsLargeEnough)
{
  const Vector<3> s(0.3, -0.2, 0.5);
  const Vector<3> Bs = s;  // B = I
  Vector<3> y(0.9, -0.1, 0.7);  // s^T y = 0.64 > 0.2 s^T B s = 0.076: no damping
  const Vector<3> y0 = y;
  const BfgsUpdate u = powell_damping(s, y, Bs, true);
  EXPECT_TRUE(u.applied);
  EXPECT_FALSE(u.damped);
  EXPECT_EQ(y, y0);
}

TEST(PowellDamping, KeepsTheModelPositiveDefiniteUnderNegativeCurvature)
{
  const Vector<2> s(1.0, 0.0);
  const Vector<2> Bs = s;  // B = I
  Vector<2> y(-1.0, 0.5);  // s^T y < 0: plain BFGS would lose definiteness
  const BfgsUpdate u = powell_damping(s, y, Bs, true);
  EXPECT_TRUE(u.applied);
  EXPECT_TRUE(u.damped);
  // Powell's theta makes s^T r = 0.2 s^T B s exactly.
  EXPECT_NEAR(s.dot(y), 0.2, 1e-15);
  Matrix<2, 2> L = pkc::test::bfgs_updated<2>(Matrix<2, 2>::Identity(), s, y);
  EXPECT_TRUE(pkc::linalg::cholesky_factor(L));
}

TEST(PowellDamping, RefusesTheUpdateWithoutCurvatureInformation)
{
  const Vector<2> s = Vector<2>::Zero();
  Vector<2> y(1.0, 1.0);
  EXPECT_FALSE(powell_damping(s, y, s, true).applied);
  // Undamped (the unconstrained, Wolfe-searched case) a non-positive s^T y is refused too.
  const Vector<2> step(1.0, 0.0);
  Vector<2> negative(-1.0, 0.0);
  EXPECT_FALSE(powell_damping(step, negative, step, false).applied);
}

TEST(CholeskyInverseTranspose, GivesTheInverseOfTheMatrix)
{
  Matrix<3, 3> A;
  A << 4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0;
  Matrix<3, 3> L = A;
  ASSERT_TRUE(pkc::linalg::cholesky_factor(L));
  Matrix<3, 3> J;
  pkc::linalg::cholesky_inverse_transpose(L, J);
  EXPECT_LT((J * J.transpose() * A - Matrix<3, 3>::Identity()).lpNorm<Eigen::Infinity>(), 1e-14);
}

TEST(CholeskyInverseTranspose, InPlaceFormEqualsTheTwoBufferForm)
{
  Matrix<4, 4> M;
  M << 1.0, 0.3, -0.2, 0.5, 0.1, 2.0, 0.4, -0.3, -0.6, 0.2, 1.5, 0.7, 0.3, -0.1, 0.2, 1.2;
  const Matrix<4, 4> A = M * M.transpose() + 0.5 * Matrix<4, 4>::Identity();
  Matrix<4, 4> L = A;
  ASSERT_TRUE(pkc::linalg::cholesky_factor(L));
  Matrix<4, 4> J;
  pkc::linalg::cholesky_inverse_transpose(L, J);
  Matrix<4, 4> Z = A;
  ASSERT_TRUE(pkc::linalg::cholesky_inverse_transpose_in_place(Z));
  // Both are L^{-T} by substitutions of at most 4 terms on order-1 data: a few ulps apart.
  EXPECT_LT((Z - J).lpNorm<Eigen::Infinity>(), 1e-14);
  EXPECT_LT((Z * Z.transpose() * A - Matrix<4, 4>::Identity()).lpNorm<Eigen::Infinity>(), 1e-14);
  for (int i = 1; i < 4; ++i) {
    for (int j = 0; j < i; ++j) {
      EXPECT_EQ(Z(i, j), 0.0);  // upper triangular
    }
  }
}

TEST(CholeskyInverseTranspose, InPlaceFormRejectsAnIndefiniteMatrix)
{
  Matrix<2, 2> A;
  A << 1.0, 2.0, 2.0, 1.0;
  EXPECT_FALSE(pkc::linalg::cholesky_inverse_transpose_in_place(A));
}

}  // namespace
