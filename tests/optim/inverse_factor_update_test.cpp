// Powell's O(n^2) BFGS update of the inverse factor Z (Z Z^T = B^{-1}) the SQP hands the QP, and
// the blocked inner product the QP and the update use.

#include "optim/linalg/cholesky.hpp"
#include "optim/linalg/dot.hpp"
#include "optim/quasi_newton/damped_bfgs.hpp"
#include "optim/quasi_newton/inverse_factor_update.hpp"
#include "tests/optim/dense_bfgs.hpp"
#include "tests/optim/random_matrices.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace {

using namespace pkc::optim;

constexpr int n = 9;  // odd, so the four-way blocked loops also run their tails

Matrix<n, n> random_spd(std::uint64_t seed) { return pkc::test::random_spd<n>(seed); }

Vector<n> random_vector(std::uint64_t seed, double a, double b) { return pkc::test::random_vector<n>(seed, a, b); }

Matrix<n, n> inverse_factor_of(const Matrix<n, n>& B)
{
  Matrix<n, n> L = B;
  EXPECT_TRUE(pkc::linalg::cholesky_factor(L));
  Matrix<n, n> Z;
  pkc::linalg::cholesky_inverse_transpose(L, Z);
  return Z;
}

// B of order 1 with condition number below ~1e2 (M M^T + I/2 with |M_ij| <= 1): rounding in the
// O(n) operations per entry stays within a few hundred ulps, so 1e-12 relative is a safe bound
// that a wrong formula (an O(1) error) cannot meet.
constexpr double kTolerance = 1e-12;
constexpr double kAny = std::numeric_limits<double>::infinity();  // no bound on the mismatch

TEST(InverseFactorUpdate, GivesTheInverseOfTheBfgsUpdatedMatrix)
{
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Matrix<n, n> B = random_spd(seed);
    Matrix<n, n> Z = inverse_factor_of(B);
    const Vector<n> s = random_vector(100 + seed, -1.0, 1.0);
    Vector<n> y = B * s + 0.3 * random_vector(200 + seed, -1.0, 1.0);  // some curvature change
    const Vector<n> Bs = B * s;
    ASSERT_TRUE(powell_damping(s, y, Bs, true).applied);
    InverseFactorWorkspace<n> ws;
    ASSERT_TRUE(inverse_factor_update(Z, s, y, Bs, kAny, ws).applied) << "seed " << seed;
    const Matrix<n, n> residual = Z * Z.transpose() * pkc::test::bfgs_updated<n>(B, s, y) - Matrix<n, n>::Identity();
    EXPECT_LT(residual.lpNorm<Eigen::Infinity>(), kTolerance) << "seed " << seed;
  }
}

TEST(InverseFactorUpdate, HoldsThroughDampedUpdatesUnderNegativeCurvature)
{
  const Matrix<n, n> B = random_spd(7);
  Matrix<n, n> Z = inverse_factor_of(B);
  const Vector<n> s = random_vector(8, -1.0, 1.0);
  Vector<n> y = -0.5 * (B * s);  // s^T y < 0: Powell's damping replaces y
  const Vector<n> Bs = B * s;
  const BfgsUpdate b = powell_damping(s, y, Bs, true);
  ASSERT_TRUE(b.applied);
  ASSERT_TRUE(b.damped);
  InverseFactorWorkspace<n> ws;
  ASSERT_TRUE(inverse_factor_update(Z, s, y, Bs, kAny, ws).applied);
  const Matrix<n, n> updated = pkc::test::bfgs_updated<n>(B, s, y);
  EXPECT_LT((Z * Z.transpose() * updated - Matrix<n, n>::Identity()).lpNorm<Eigen::Infinity>(), kTolerance);
}

TEST(InverseFactorUpdate, SatisfiesTheSecantConditionWhateverTheFactor)
{
  // Z is deliberately not a factor of B^{-1}: the secant condition Z+ Z+^T r = s still holds.
  const Matrix<n, n> B = random_spd(11);
  Matrix<n, n> Z = 2.0 * inverse_factor_of(B);
  const Vector<n> s = random_vector(12, -1.0, 1.0);
  const Vector<n> r = B * s + 0.1 * random_vector(13, -1.0, 1.0);
  const Vector<n> Bs = B * s;
  InverseFactorWorkspace<n> ws;
  ASSERT_TRUE(inverse_factor_update(Z, s, r, Bs, kAny, ws).applied);
  EXPECT_LT((Z * Z.transpose() * r - s).lpNorm<Eigen::Infinity>(), kTolerance * s.lpNorm<Eigen::Infinity>());
}

TEST(InverseFactorUpdate, ReportsHowFarBsIsFromTheModelsBs)
{
  const Matrix<n, n> B = random_spd(21);
  const Vector<n> s = random_vector(22, -1.0, 1.0);
  const Vector<n> r = B * s;
  const Vector<n> Bs = B * s;
  InverseFactorWorkspace<n> ws;
  Matrix<n, n> consistent = inverse_factor_of(B);
  EXPECT_LT(inverse_factor_update(consistent, s, r, Bs, kAny, ws).mismatch, kTolerance);
  // Z Z^T = 4 B^{-1}: Z Z^T B s = 4 s, a relative mismatch of exactly 3.
  Matrix<n, n> drifted = 2.0 * inverse_factor_of(B);
  EXPECT_NEAR(inverse_factor_update(drifted, s, r, Bs, kAny, ws).mismatch, 3.0, 1e-12);
}

TEST(InverseFactorUpdate, RefusesABsThatIsNotTheModelsAndLeavesTheFactorUnchanged)
{
  const Matrix<n, n> B = random_spd(41);
  Matrix<n, n> Z = inverse_factor_of(B);
  const Matrix<n, n> Z0 = Z;
  const Vector<n> s = random_vector(42, -1.0, 1.0);
  const Vector<n> r = B * s;
  const Vector<n> off = B * s + 1e-6 * random_vector(43, -1.0, 1.0);  // as a step at the QP's tolerance
  InverseFactorWorkspace<n> ws;
  const InverseFactorUpdate u = inverse_factor_update(Z, s, r, off, 1e-8, ws);
  EXPECT_FALSE(u.applied);
  EXPECT_GT(u.mismatch, 1e-8);
  EXPECT_EQ(Z, Z0);
  EXPECT_TRUE(inverse_factor_update(Z, s, r, (B * s).eval(), 1e-8, ws).applied);
}

TEST(InverseFactorUpdate, LeavesTheFactorUnchangedWithoutPositiveCurvature)
{
  const Matrix<n, n> B = random_spd(31);
  Matrix<n, n> Z = inverse_factor_of(B);
  const Matrix<n, n> Z0 = Z;
  const Vector<n> s = random_vector(32, -1.0, 1.0);
  const Vector<n> r = -s;  // s^T r < 0
  InverseFactorWorkspace<n> ws;
  EXPECT_FALSE(inverse_factor_update(Z, s, r, (B * s).eval(), kAny, ws).applied);
  EXPECT_EQ(Z, Z0);
}

TEST(LinalgDot, EqualsTheSumOfProductsForEveryTailLength)
{
  // Integers: every partial sum is exact, so any order of summation gives the same value.
  std::array<double, 11> a{};
  std::array<double, 11> b{};
  for (int i = 0; i < 11; ++i) {
    a[static_cast<std::size_t>(i)] = i + 1;
    b[static_cast<std::size_t>(i)] = 2 * i - 7;
  }
  for (int len = 0; len <= 11; ++len) {
    double expected = 0.0;
    for (int i = 0; i < len; ++i) {
      expected += a[static_cast<std::size_t>(i)] * b[static_cast<std::size_t>(i)];
    }
    EXPECT_EQ(pkc::linalg::dot(a.data(), b.data(), len), expected) << "length " << len;
  }
}

// The QP picks the sparse form by the normal's nonzero count, so both must give the same bits:
// non-integer data, where the order of summation shows, every length and every support.
TEST(LinalgDot, SparseFormGivesTheBitsOfTheDenseOne)
{
  constexpr int kMax = 11;
  std::array<double, kMax> a{};
  for (int i = 0; i < kMax; ++i) {
    a[static_cast<std::size_t>(i)] = std::sin(1.0 + 0.7 * i) * std::pow(10.0, (i % 5) - 2);
  }
  for (int len = 0; len <= kMax; ++len) {
    for (unsigned support = 0; support < (1U << len); ++support) {
      std::array<double, kMax> b{};
      std::array<int, kMax> idx{};
      int count = 0;
      for (int i = 0; i < len; ++i) {
        if ((support >> i) & 1U) {
          b[static_cast<std::size_t>(i)] = std::cos(0.3 + 1.9 * i) * std::pow(10.0, 2 - (i % 4));
          idx[static_cast<std::size_t>(count++)] = i;
        }
      }
      const double dense = pkc::linalg::dot(a.data(), b.data(), len);
      const double sparse = pkc::linalg::sparse_dot(a.data(), b.data(), len, idx.data(), count);
      ASSERT_EQ(std::memcmp(&dense, &sparse, sizeof dense), 0) << "length " << len << ", support " << support;
    }
  }
}

}  // namespace
