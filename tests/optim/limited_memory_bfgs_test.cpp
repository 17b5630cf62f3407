// The limited-memory BFGS model (two-loop recursion) and the SQP's unconstrained path with it.

#include "optim/quasi_newton/limited_memory_bfgs.hpp"
#include "optim/sqp_solver.hpp"
#include "tests/optim/hs_problems.hpp"
#include "tests/optim/random_matrices.hpp"
#include "tests/support/allocation_counter.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

namespace {

using namespace pkc::optim;

constexpr int n = 7;
using Lbfgs = LimitedMemoryBfgs<n, 4>;

Vector<n> random_vector(std::uint64_t seed) { return pkc::test::random_vector<n>(seed, -1.0, 1.0); }

// Curvature pairs of a quadratic with Hessian A (SPD): y = A s.
Matrix<n, n> random_spd(std::uint64_t seed) { return pkc::test::random_spd<n>(seed); }

Matrix<n, n> explicit_inverse(Lbfgs& model)
{
  Matrix<n, n> H;
  for (int j = 0; j < n; ++j) {
    Vector<n> out;
    model.apply_inverse(Vector<n>::Unit(j), out);
    H.col(j) = out;
  }
  return H;
}

// Well-conditioned pairs (A has eigenvalues in [0.5, ~10]): the recursion's O(m n) operations
// round to a few ulps, so 1e-12 relative separates a correct recursion from a wrong one.
constexpr double kTolerance = 1e-12;

TEST(LimitedMemoryBfgs, IsTheIdentityWithoutPairs)
{
  Lbfgs model;
  EXPECT_EQ(model.pairs(), 0);
  EXPECT_TRUE(explicit_inverse(model).isApprox(Matrix<n, n>::Identity(), kTolerance));
}

TEST(LimitedMemoryBfgs, SatisfiesTheSecantConditionOfTheNewestPair)
{
  const Matrix<n, n> A = random_spd(3);
  Lbfgs model;
  for (std::uint64_t k = 1; k <= 6; ++k) {
    const Vector<n> s = random_vector(10 + k);
    const Vector<n> y = A * s;
    ASSERT_TRUE(model.push(s, y));
    Vector<n> Hy;
    model.apply_inverse(y, Hy);
    EXPECT_LT((Hy - s).norm(), kTolerance * s.norm()) << "after pair " << k;
  }
}

TEST(LimitedMemoryBfgs, IsSymmetricPositiveDefinite)
{
  const Matrix<n, n> A = random_spd(4);
  Lbfgs model;
  for (std::uint64_t k = 1; k <= 3; ++k) {
    const Vector<n> s = random_vector(20 + k);
    ASSERT_TRUE(model.push(s, A * s));
  }
  const Matrix<n, n> H = explicit_inverse(model);
  EXPECT_LT((H - H.transpose()).norm(), kTolerance * H.norm());
  const Eigen::SelfAdjointEigenSolver<Matrix<n, n>> eig(0.5 * (H + H.transpose()));
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

// Nocedal & Wright eq. (7.19) for the pairs 1 (older) and 2 (newer), as matrix products:
// H = V2^T V1^T H0 V1 V2 + rho1 V2^T s1 s1^T V2 + rho2 s2 s2^T, V_i = I - rho_i y_i s_i^T,
// H0 = (s2^T y2 / y2^T y2) I.
TEST(LimitedMemoryBfgs, EqualsTheExplicitBfgsProductForTwoPairs)
{
  const Matrix<n, n> A = random_spd(5);
  const Vector<n> s1 = random_vector(31);
  const Vector<n> s2 = random_vector(32);
  const Vector<n> y1 = A * s1;
  const Vector<n> y2 = A * s2;
  Lbfgs model;
  ASSERT_TRUE(model.push(s1, y1));
  ASSERT_TRUE(model.push(s2, y2));

  const Matrix<n, n> I = Matrix<n, n>::Identity();
  const double rho1 = 1.0 / s1.dot(y1);
  const double rho2 = 1.0 / s2.dot(y2);
  const Matrix<n, n> V1 = I - rho1 * y1 * s1.transpose();
  const Matrix<n, n> V2 = I - rho2 * y2 * s2.transpose();
  const Matrix<n, n> H0 = (s2.dot(y2) / y2.squaredNorm()) * I;
  const Matrix<n, n> expected = V2.transpose() * V1.transpose() * H0 * V1 * V2 +
                                rho1 * V2.transpose() * s1 * s1.transpose() * V2 + rho2 * s2 * s2.transpose();
  EXPECT_TRUE(explicit_inverse(model).isApprox(expected, kTolerance));
}

TEST(LimitedMemoryBfgs, ForgetsTheOldestPairBeyondItsHistory)
{
  const Matrix<n, n> A = random_spd(6);
  Lbfgs all;
  all.set_history(3);
  Lbfgs newest;
  newest.set_history(3);
  for (std::uint64_t k = 1; k <= 5; ++k) {
    const Vector<n> s = random_vector(40 + k);
    ASSERT_TRUE(all.push(s, A * s));
    if (k >= 3) {
      ASSERT_TRUE(newest.push(s, A * s));
    }
  }
  EXPECT_EQ(all.pairs(), 3);
  EXPECT_TRUE(explicit_inverse(all).isApprox(explicit_inverse(newest), kTolerance));
}

TEST(LimitedMemoryBfgs, RejectsPairsWithoutPositiveCurvature)
{
  Lbfgs model;
  const Vector<n> s = random_vector(50);
  EXPECT_FALSE(model.push(s, -s));
  EXPECT_FALSE(model.push(s, Vector<n>::Zero()));
  EXPECT_EQ(model.pairs(), 0);
}

SqpSettings limited_memory(int history)
{
  SqpSettings s;
  s.limited_memory_history = history;
  return s;
}

SqpSolver<pkc::test::hs::ExtendedRosenbrock10> g_extended{limited_memory(5)};
SqpSolver<pkc::test::hs::Rosenbrock> g_rosenbrock{limited_memory(5)};

TEST(SqpSolverLimitedMemory, MinimisesTheRosenbrockFunctions)
{
  pkc::test::hs::Rosenbrock r;
  ASSERT_EQ(g_rosenbrock.solve(r, pkc::test::hs::Rosenbrock::start()), SolveStatus::converged);
  EXPECT_LT((g_rosenbrock.x() - pkc::test::hs::Rosenbrock::solution()).lpNorm<Eigen::Infinity>(), 1e-6);
  pkc::test::hs::ExtendedRosenbrock10 e;
  ASSERT_EQ(g_extended.solve(e, pkc::test::hs::ExtendedRosenbrock10::start()), SolveStatus::converged);
  EXPECT_LT((g_extended.x() - pkc::test::hs::ExtendedRosenbrock10::solution()).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LT(g_extended.objective(), 1e-12);
}

SqpSolver<pkc::test::hs::ExtendedRosenbrock10> g_extended_stepped{limited_memory(5)};

TEST(SqpSolverLimitedMemory, SteppedSolveIsBitIdenticalToOneCall)
{
  pkc::test::hs::ExtendedRosenbrock10 e;
  ASSERT_EQ(g_extended.solve(e, pkc::test::hs::ExtendedRosenbrock10::start()), SolveStatus::converged);
  g_extended_stepped.start(e, pkc::test::hs::ExtendedRosenbrock10::start());
  int slices = 0;
  while (g_extended_stepped.step(e, 1) == SolveStatus::running) {
    ++slices;
  }
  EXPECT_EQ(g_extended_stepped.status(), SolveStatus::converged);
  EXPECT_GT(slices, 1);
  EXPECT_EQ(std::memcmp(g_extended.x().data(), g_extended_stepped.x().data(), sizeof(double) * 10), 0);
  EXPECT_EQ(g_extended.report().iterations, g_extended_stepped.report().iterations);
}

TEST(SqpSolverLimitedMemory, SolveMakesNoHeapAllocation)
{
  pkc::test::hs::ExtendedRosenbrock10 e;
  pkc::test::NoHeapScope scope;
  const SolveStatus status = g_extended.solve(e, pkc::test::hs::ExtendedRosenbrock10::start());
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(status, SolveStatus::converged);
}

// The option only applies where there is nothing for a QP to do: with finite bounds the
// iterates must stay the dense-model ones, bit for bit.
TEST(SqpSolverLimitedMemory, LeavesBoundedProblemsOnTheDenseModel)
{
  pkc::test::hs::Hs001 problem;  // Rosenbrock with x2 >= -1.5
  SqpSolver<pkc::test::hs::Hs001> dense{SqpSettings{}};
  SqpSolver<pkc::test::hs::Hs001> limited{limited_memory(5)};
  ASSERT_EQ(dense.solve(problem, pkc::test::hs::Hs001::start()), SolveStatus::converged);
  ASSERT_EQ(limited.solve(problem, pkc::test::hs::Hs001::start()), SolveStatus::converged);
  EXPECT_EQ(dense.report().iterations, limited.report().iterations);
  EXPECT_EQ(dense.x(), limited.x());
}

}  // namespace
