// Goldfarb-Idnani QP: KKT conditions on random strictly convex QPs, warm starts, infeasibility,
// two-sided rows against the same rows split in two.

#include "optim/linalg/cholesky.hpp"
#include "optim/qp/dual_active_set_qp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

namespace {

using namespace pkc::optim;

constexpr double inf = std::numeric_limits<double>::infinity();

// SplitMix64 (as in the project's benchmark definitions) for reproducible random data.
class SplitMix {
public:
  explicit SplitMix(std::uint64_t seed) : x_(seed) {}
  double uniform(double a, double b)
  {
    x_ += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = x_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return a + (b - a) * static_cast<double>(z >> 11) * 0x1.0p-53;
  }

private:
  std::uint64_t x_;
};

constexpr int n = 8;
constexpr int me = 2;
constexpr int mi = 12;

// The QP reads H through an inverse factor the caller owns and keeps alive: here L^{-T} of H's
// Cholesky factor, kept beside the solver.
template <typename Qp>
struct InverseFactor {
  static constexpr int size = Qp::nv - 1;
  Matrix<size, size> J;
  [[nodiscard]] bool set(Qp& qp, const Matrix<size, size>& H)
  {
    J = H;
    if (!pkc::linalg::cholesky_inverse_transpose_in_place(J)) {
      return false;
    }
    qp.set_inverse_factor(J);
    return true;
  }
};

// The data of a QP with `rows` one-sided inequality rows, and the solver's view of it.
template <int rows>
struct QpData {
  Matrix<n, n> H;
  Vector<n> g;
  Matrix<me, n> Ae;
  Vector<me> ce;
  Matrix<rows, n> Ai;
  Vector<rows> ci;
  Vector<n> lower;
  Vector<n> upper;
  QpProblem<n, me, rows> view() const { return {g, Ae, ce, Ai, ci, lower, upper}; }
};
using RandomQp = QpData<mi>;

// Constraints built around a random point d0 that satisfies them all, so the QP is feasible.
RandomQp make_random_qp(std::uint64_t seed)
{
  SplitMix rng(seed);
  RandomQp qp;
  Matrix<n, n> M;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      M(i, j) = rng.uniform(-1.0, 1.0);
    }
  }
  qp.H = M * M.transpose() + 0.1 * Matrix<n, n>::Identity();
  Vector<n> d0;
  for (int i = 0; i < n; ++i) {
    qp.g(i) = rng.uniform(-5.0, 5.0);
    d0(i) = rng.uniform(-0.5, 0.5);
    qp.lower(i) = i % 3 == 0 ? -inf : d0(i) - rng.uniform(0.0, 1.0);
    qp.upper(i) = i % 4 == 1 ? inf : d0(i) + rng.uniform(0.0, 1.0);
  }
  for (int r = 0; r < me; ++r) {
    for (int j = 0; j < n; ++j) {
      qp.Ae(r, j) = rng.uniform(-1.0, 1.0);
    }
    qp.ce(r) = -qp.Ae.row(r).dot(d0);
  }
  for (int r = 0; r < mi; ++r) {
    for (int j = 0; j < n; ++j) {
      qp.Ai(r, j) = rng.uniform(-1.0, 1.0);
    }
    qp.ci(r) = -qp.Ai.row(r).dot(d0) - rng.uniform(0.0, 0.5);
  }
  return qp;
}

// Residuals of the KKT conditions of the QP at the solver's answer.
struct Kkt {
  double stationarity = 0.0;
  double primal = 0.0;
  double dual = 0.0;
  double complementarity = 0.0;
};

Kkt kkt_residuals(const RandomQp& qp, const DualActiveSetQp<n, me, mi>& solver)
{
  Kkt k;
  const Vector<n>& d = solver.d();
  const Vector<n> r = qp.H * d + qp.g + qp.Ae.transpose() * solver.lambda() + qp.Ai.transpose() * solver.mu() + solver.z();
  k.stationarity = r.lpNorm<Eigen::Infinity>();
  k.primal = (qp.Ae * d + qp.ce).lpNorm<Eigen::Infinity>();
  const Vector<mi> gi = qp.Ai * d + qp.ci;
  for (int i = 0; i < mi; ++i) {
    k.primal = std::max(k.primal, gi(i));
    k.dual = std::max(k.dual, -solver.mu()(i));
    k.complementarity = std::max(k.complementarity, std::abs(solver.mu()(i) * gi(i)));
  }
  for (int j = 0; j < n; ++j) {
    k.primal = std::max({k.primal, qp.lower(j) - d(j), d(j) - qp.upper(j)});
    const double z = solver.z()(j);
    const double gap = z < 0.0 ? d(j) - qp.lower(j) : qp.upper(j) - d(j);
    if (z != 0.0) {
      k.complementarity = std::max(k.complementarity, std::abs(z * gap));
    }
  }
  return k;
}

// Data of order 1 and condition numbers below ~1e3: residuals of a backward-stable active-set
// solve are a few hundred ulps; 1e-9 leaves margin without hiding a wrong active set (which
// shows as O(1) residuals).
constexpr double kKktTolerance = 1e-9;

TEST(DualActiveSetQp, SatisfiesKktConditionsOnRandomFeasibleProblems)
{
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const RandomQp qp = make_random_qp(seed);
    DualActiveSetQp<n, me, mi> solver;
    InverseFactor<decltype(solver)> solver_factor;
    ASSERT_TRUE(solver_factor.set(solver, qp.H));
    ASSERT_EQ(solver.solve(qp.view(), QpOptions{}), QpStatus::solved) << "seed " << seed;
    const Kkt k = kkt_residuals(qp, solver);
    EXPECT_LT(k.stationarity, kKktTolerance) << "seed " << seed;
    EXPECT_LT(k.primal, kKktTolerance) << "seed " << seed;
    EXPECT_LE(k.dual, 0.0) << "seed " << seed;
    EXPECT_LT(k.complementarity, kKktTolerance) << "seed " << seed;
  }
}

TEST(DualActiveSetQp, InverseFactorOfAnyOrthogonalFormGivesTheSameSolution)
{
  // J = L^{-T} Q with Q a Householder reflection: J J^T = H^{-1} as for L^{-T}, so the QP (which
  // is strictly convex, its solution unique) must return the same step and multipliers, up to
  // rounding of order cond(H) eps ~ 1e-13 for these data.
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const RandomQp qp = make_random_qp(seed);
    DualActiveSetQp<n, me, mi> reference;
    InverseFactor<decltype(reference)> reference_factor;
    ASSERT_TRUE(reference_factor.set(reference, qp.H));
    ASSERT_EQ(reference.solve(qp.view(), QpOptions{}), QpStatus::solved);
    Matrix<n, n> L = qp.H;
    ASSERT_TRUE(pkc::linalg::cholesky_factor(L));
    Matrix<n, n> J;
    pkc::linalg::cholesky_inverse_transpose(L, J);
    SplitMix rng(1000 + seed);
    Vector<n> v;
    for (int i = 0; i < n; ++i) {
      v(i) = rng.uniform(-1.0, 1.0);
    }
    const Matrix<n, n> Q = Matrix<n, n>::Identity() - 2.0 * v * v.transpose() / v.squaredNorm();
    DualActiveSetQp<n, me, mi> solver;
    const Matrix<n, n> JQ = J * Q;
    solver.set_inverse_factor(JQ);
    ASSERT_EQ(solver.solve(qp.view(), QpOptions{}), QpStatus::solved) << "seed " << seed;
    EXPECT_LT((solver.d() - reference.d()).lpNorm<Eigen::Infinity>(), kKktTolerance) << "seed " << seed;
    EXPECT_LT((solver.mu() - reference.mu()).lpNorm<Eigen::Infinity>(), kKktTolerance) << "seed " << seed;
    EXPECT_LT((solver.lambda() - reference.lambda()).lpNorm<Eigen::Infinity>(), kKktTolerance) << "seed " << seed;
    EXPECT_LT(kkt_residuals(qp, solver).stationarity, kKktTolerance) << "seed " << seed;
  }
}

// A solver with the cold solution of a random QP behind it, so that a warm start has an active
// set to begin from.
struct SolvedOnce {
  RandomQp qp;
  DualActiveSetQp<n, me, mi> solver;
  InverseFactor<DualActiveSetQp<n, me, mi>> factor;
  Vector<n> d;
  int iterations = 0;

  explicit SolvedOnce(std::uint64_t seed) : qp(make_random_qp(seed))
  {
    EXPECT_TRUE(factor.set(solver, qp.H));
    EXPECT_EQ(solver.solve(qp.view(), QpOptions{}), QpStatus::solved);
    EXPECT_GT(solver.active_count(), me);  // a warm start needs active inequalities to mean something
    d = solver.d();
    iterations = solver.iterations();
  }
};

TEST(DualActiveSetQp, WarmStartReachesTheColdSolutionInFewerChanges)
{
  auto once = std::make_unique<SolvedOnce>(7);
  QpOptions warm;
  warm.warm_start = true;
  ASSERT_EQ(once->solver.solve(once->qp.view(), warm), QpStatus::solved);
  EXPECT_TRUE(once->solver.warm_start_accepted());
  EXPECT_LT((once->solver.d() - once->d).lpNorm<Eigen::Infinity>(), 1e-12);
  // Forced adds still count, but no add is undone by a drop.
  EXPECT_LE(once->solver.iterations(), once->iterations);
}

TEST(DualActiveSetQp, TheColdRestartAfterARejectedWarmStartHasTheWholeIterationBudget)
{
  auto once = std::make_unique<SolvedOnce>(7);
  // The gradient reversed: the remembered active set now has multipliers of the wrong sign.
  RandomQp second = once->qp;
  second.g = -once->qp.g;
  DualActiveSetQp<n, me, mi> cold;
  InverseFactor<decltype(cold)> cold_factor;
  ASSERT_TRUE(cold_factor.set(cold, second.H));
  ASSERT_EQ(cold.solve(second.view(), QpOptions{}), QpStatus::solved);
  QpOptions warm;
  warm.warm_start = true;
  warm.max_iterations = cold.iterations();  // exactly what the cold solve needs
  DualActiveSetQp<n, me, mi>& solver = once->solver;
  ASSERT_EQ(solver.solve(second.view(), warm), QpStatus::solved);
  EXPECT_FALSE(solver.warm_start_accepted());
  EXPECT_GT(solver.iterations(), cold.iterations());  // the rejected attempt is counted
  EXPECT_LT((solver.d() - cold.d()).lpNorm<Eigen::Infinity>(), 1e-12);
}

// The remembered active set is larger than the whole budget of the next QP, whose inequalities
// and bounds are all slack: the warm attempt runs out during its forced adds, and that rejects it
// like a multiplier of the wrong sign, so the cold run still solves within the budget.
TEST(DualActiveSetQp, AWarmStartThatExhaustsTheBudgetInItsForcedAddsIsRejectedAndSolvedCold)
{
  auto once = std::make_unique<SolvedOnce>(7);
  RandomQp slack = once->qp;
  slack.ci.array() -= 1e3;
  slack.lower.setConstant(-inf);
  slack.upper.setConstant(inf);
  QpOptions warm;
  warm.warm_start = true;
  warm.max_iterations = me;  // the equalities only: what the cold solve needs
  ASSERT_GT(once->solver.active_count(), warm.max_iterations);
  DualActiveSetQp<n, me, mi>& solver = once->solver;
  ASSERT_EQ(solver.solve(slack.view(), warm), QpStatus::solved);
  EXPECT_FALSE(solver.warm_start_accepted());
  EXPECT_EQ(solver.active_count(), me);
  const Vector<n> stationarity = slack.H * solver.d() + slack.g + slack.Ae.transpose() * solver.lambda();
  EXPECT_LT(stationarity.lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT((slack.Ae * solver.d() + slack.ce).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(DualActiveSetQp, UnconstrainedMinimumSolvesTheNewtonSystem)
{
  const RandomQp qp = make_random_qp(3);
  DualActiveSetQp<n, 0, 0> solver;
  InverseFactor<decltype(solver)> solver_factor;
  ASSERT_TRUE(solver_factor.set(solver, qp.H));
  const Matrix<0, n> none;
  const Vector<0> empty;
  Vector<n> lower = Vector<n>::Constant(-inf);
  Vector<n> upper = Vector<n>::Constant(inf);
  ASSERT_EQ(solver.solve({qp.g, none, empty, none, empty, lower, upper}, QpOptions{}), QpStatus::solved);
  EXPECT_LT((qp.H * solver.d() + qp.g).lpNorm<Eigen::Infinity>(), 1e-12 * qp.g.lpNorm<Eigen::Infinity>() * 1e3);
}

TEST(DualActiveSetQp, RefusesToSolveWithoutAnInverseFactor)
{
  DualActiveSetQp<2, 0, 0> solver;
  const Vector<2> g(1.0, 0.0);
  const Matrix<0, 2> none;
  const Vector<0> empty;
  const Vector<2> lower = Vector<2>::Constant(-inf);
  const Vector<2> upper = Vector<2>::Constant(inf);
  EXPECT_EQ(solver.solve({g, none, empty, none, empty, lower, upper}, QpOptions{}), QpStatus::not_positive_definite);
}

// d1 >= 1 and d1 <= 0 as general rows.
struct InconsistentQp {
  Matrix<2, 2> H = Matrix<2, 2>::Identity();
  Vector<2> g = Vector<2>::Zero();
  Matrix<0, 2> Ae;
  Vector<0> ce;
  Matrix<2, 2> Ai;
  Vector<2> ci;
  Vector<2> lower = Vector<2>::Constant(-inf);
  Vector<2> upper = Vector<2>::Constant(inf);
  InconsistentQp()
  {
    Ai << -1.0, 0.0, 1.0, 0.0;
    ci << 1.0, 0.0;
  }
  QpProblem<2, 0, 2> view() const { return {g, Ae, ce, Ai, ci, lower, upper}; }
};

TEST(DualActiveSetQp, ReportsInconsistentConstraintsAsInfeasible)
{
  const InconsistentQp qp;
  DualActiveSetQp<2, 0, 2> solver;
  InverseFactor<decltype(solver)> solver_factor;
  ASSERT_TRUE(solver_factor.set(solver, qp.H));
  EXPECT_EQ(solver.solve(qp.view(), QpOptions{}), QpStatus::infeasible);
}

// d0 + d1 = 1 and a second equality row that repeats it, scaled, or contradicts it.
QpStatus solve_with_second_equality(double scale, double rhs, Vector<2>& d)
{
  Matrix<2, 2> H = Matrix<2, 2>::Identity();
  const Vector<2> g = Vector<2>::Zero();
  Matrix<2, 2> Ae;
  Ae << 1.0, 1.0, scale, scale;
  const Vector<2> ce(-1.0, -rhs);
  const Matrix<0, 2> Ai;
  const Vector<0> ci;
  const Vector<2> lower = Vector<2>::Constant(-inf);
  const Vector<2> upper = Vector<2>::Constant(inf);
  DualActiveSetQp<2, 2, 0> solver;
  InverseFactor<decltype(solver)> solver_factor;
  EXPECT_TRUE(solver_factor.set(solver, H));
  const QpStatus status = solver.solve({g, Ae, ce, Ai, ci, lower, upper}, QpOptions{});
  d = solver.d();
  return status;
}

TEST(DualActiveSetQp, ARedundantEqualityThatHoldsIsSkipped)
{
  // Goldfarb and Idnani: a dependent constraint with nothing to drop proves infeasibility only
  // if it is violated. A Jacobian with a repeated row (or a zero row with c = 0) is such a case.
  for (const double scale : {1.0, 2.0, 0.0}) {
    Vector<2> d;
    ASSERT_EQ(solve_with_second_equality(scale, scale, d), QpStatus::solved) << "scale " << scale;
    EXPECT_NEAR(d(0), 0.5, 1e-15) << "scale " << scale;
    EXPECT_NEAR(d(1), 0.5, 1e-15) << "scale " << scale;
  }
}

TEST(DualActiveSetQp, ADependentEqualityThatIsViolatedIsInfeasible)
{
  Vector<2> d;
  EXPECT_EQ(solve_with_second_equality(1.0, 2.0, d), QpStatus::infeasible);
  EXPECT_EQ(solve_with_second_equality(0.0, 1.0, d), QpStatus::infeasible);  // 0 = 1
}

TEST(DualActiveSetQp, ElasticModeSolvesInconsistentConstraintsWithFullRelaxation)
{
  // Only the violated row (ci > 0) is relaxed: d1 >= 1 - delta and d1 <= 0 hold together only
  // for delta = 1, so the relaxed solution is d = 0, delta = 1.
  const InconsistentQp qp;
  DualActiveSetQp<2, 0, 2> solver;
  InverseFactor<decltype(solver)> solver_factor;
  ASSERT_TRUE(solver_factor.set(solver, qp.H));
  QpOptions elastic;
  elastic.elastic = true;
  ASSERT_EQ(solver.solve(qp.view(), elastic), QpStatus::solved);
  EXPECT_NEAR(solver.delta(), 1.0, 1e-12);
  EXPECT_NEAR(solver.d()(0), 0.0, 1e-12);
}

TEST(DualActiveSetQp, ElasticModeRelaxesOnlyAsMuchAsNeeded)
{
  // d1 >= 2 (violated, relaxed to d1 >= 2 (1 - delta)) and d1 <= 1 (satisfied at d = 0, kept):
  // the least relaxation is delta = 1/2 at d1 = 1. The penalty 1e6 delta^2 dominates the
  // objective, so delta sits at its lower limit 1/2 up to ~1e-6.
  Matrix<2, 2> H = Matrix<2, 2>::Identity();
  Vector<2> g = Vector<2>::Zero();
  Matrix<0, 2> Ae;
  Vector<0> ce;
  Matrix<2, 2> Ai;
  Ai << -1.0, 0.0, 1.0, 0.0;
  Vector<2> ci(2.0, -1.0);
  Vector<2> lower = Vector<2>::Constant(-inf);
  Vector<2> upper = Vector<2>::Constant(inf);
  DualActiveSetQp<2, 0, 2> solver;
  InverseFactor<decltype(solver)> solver_factor;
  ASSERT_TRUE(solver_factor.set(solver, H));
  QpOptions elastic;
  elastic.elastic = true;
  ASSERT_EQ(solver.solve({g, Ae, ce, Ai, ci, lower, upper}, elastic), QpStatus::solved);
  EXPECT_NEAR(solver.delta(), 0.5, 1e-12);
  EXPECT_NEAR(solver.d()(0), 1.0, 1e-12);

  // The same with d1 >= 2 as the lower side of the row 2 <= d1 <= 3, relaxed to
  // d1 >= 2 (1 - delta); its upper side holds at d = 0 and is kept.
  Matrix<2, 2> Ai_range;
  Ai_range << 1.0, 0.0, 1.0, 0.0;
  const Vector<2> ci_range(-3.0, -1.0);
  const Vector<2> cl_range(-2.0, inf);
  const QpProblem<2, 0, 2> range{g, Ae, ce, Ai_range, ci_range, lower, upper, &cl_range};
  EXPECT_EQ(solver.solve(range, QpOptions{}), QpStatus::infeasible);
  ASSERT_EQ(solver.solve(range, elastic), QpStatus::solved);
  EXPECT_NEAR(solver.delta(), 0.5, 1e-12);
  EXPECT_NEAR(solver.d()(0), 1.0, 1e-12);
  EXPECT_LT(solver.mu()(0), 0.0);
}

// Two lower sides violated at d = 0, so both have a relaxation column: d1 >= 2 (1 - delta) with
// d1 <= 1 forces delta = 1/2; d2 >= 1 - delta then holds with room at the objective's d2 = 1.2
// (slack 1.2 - 1/2 = 0.7). A slack that subtracted the relaxation instead of adding it would read
// 1.2 - 1 - 1/2 < 0 there, add that side and pull d2 off its minimum.
TEST(DualActiveSetQp, ElasticModeCountsTheRelaxationInTheSlackOfAnInactiveLowerSide)
{
  const Matrix<2, 2> H = Matrix<2, 2>::Identity();
  const Vector<2> g(0.0, -1.2);
  const Matrix<0, 2> Ae;
  const Vector<0> ce;
  const Matrix<2, 2> Ai = Matrix<2, 2>::Identity();
  const Vector<2> ci = Vector<2>::Constant(-inf);  // no upper sides
  const Vector<2> cl(-2.0, -1.0);
  const Vector<2> lower = Vector<2>::Constant(-inf);
  const Vector<2> upper(1.0, inf);
  DualActiveSetQp<2, 0, 2> solver;
  InverseFactor<decltype(solver)> solver_factor;
  ASSERT_TRUE(solver_factor.set(solver, H));
  QpOptions elastic;
  elastic.elastic = true;
  ASSERT_EQ(solver.solve({g, Ae, ce, Ai, ci, lower, upper, &cl}, elastic), QpStatus::solved);
  EXPECT_NEAR(solver.delta(), 0.5, 1e-12);
  EXPECT_NEAR(solver.d()(0), 1.0, 1e-12);
  EXPECT_NEAR(solver.d()(1), 1.2, 1e-12);
  EXPECT_EQ(solver.mu()(1), 0.0);
}

// The same with upper sides, -d1 + 2 <= 0 and -d2 + 1 <= 0, in one-sided form and as rows whose
// lower sides are absent.
TEST(DualActiveSetQp, ElasticModeCountsTheRelaxationInTheSlackOfAnInactiveUpperSide)
{
  const Matrix<2, 2> H = Matrix<2, 2>::Identity();
  const Vector<2> g(0.0, -1.2);
  const Matrix<0, 2> Ae;
  const Vector<0> ce;
  const Matrix<2, 2> Ai = -Matrix<2, 2>::Identity();
  const Vector<2> ci(2.0, 1.0);
  const Vector<2> cl = Vector<2>::Constant(inf);  // no lower sides
  const Vector<2> lower = Vector<2>::Constant(-inf);
  const Vector<2> upper(1.0, inf);
  DualActiveSetQp<2, 0, 2> solver;
  InverseFactor<decltype(solver)> solver_factor;
  ASSERT_TRUE(solver_factor.set(solver, H));
  QpOptions elastic;
  elastic.elastic = true;
  const QpProblem<2, 0, 2> one_sided{g, Ae, ce, Ai, ci, lower, upper};
  const QpProblem<2, 0, 2> two_sided{g, Ae, ce, Ai, ci, lower, upper, &cl};
  for (const auto* qp : {&one_sided, &two_sided}) {
    ASSERT_EQ(solver.solve(*qp, elastic), QpStatus::solved);
    EXPECT_NEAR(solver.delta(), 0.5, 1e-12);
    EXPECT_NEAR(solver.d()(0), 1.0, 1e-12);
    EXPECT_NEAR(solver.d()(1), 1.2, 1e-12);
    EXPECT_EQ(solver.mu()(1), 0.0);
  }
}

TEST(DualActiveSetQp, EqualityMultiplierHasTheCallersSign)
{
  // min 1/2 |d|^2 + d1 s.t. d1 - 1 = 0: stationarity d1 + 1 + lambda = 0 gives lambda = -2.
  Matrix<2, 2> H = Matrix<2, 2>::Identity();
  Vector<2> g(1.0, 0.0);
  Matrix<1, 2> Ae;
  Ae << 1.0, 0.0;
  Vector<1> ce;
  ce << -1.0;
  Matrix<0, 2> Ai;
  Vector<0> ci;
  Vector<2> lower = Vector<2>::Constant(-inf);
  Vector<2> upper = Vector<2>::Constant(inf);
  DualActiveSetQp<2, 1, 0> solver;
  InverseFactor<decltype(solver)> solver_factor;
  ASSERT_TRUE(solver_factor.set(solver, H));
  ASSERT_EQ(solver.solve({g, Ae, ce, Ai, ci, lower, upper}, QpOptions{}), QpStatus::solved);
  EXPECT_NEAR(solver.d()(0), 1.0, 1e-14);
  EXPECT_NEAR(solver.lambda()(0), -2.0, 1e-14);
}

// The rows of make_random_qp(seed) with a lower side as well: Ai d + ci <= 0 <= Ai d + cl around a
// random point d0, tight enough that both sides become active; some rows have one side only.
struct TwoSidedQp {
  RandomQp base;
  Vector<mi> cl;
  QpProblem<n, me, mi> view() const
  {
    return {base.g, base.Ae, base.ce, base.Ai, base.ci, base.lower, base.upper, &cl};
  }
};

TwoSidedQp make_two_sided_qp(std::uint64_t seed)
{
  SplitMix rng(5000 + seed);
  TwoSidedQp qp{make_random_qp(seed), Vector<mi>::Zero()};
  qp.base.lower.setConstant(-inf);
  qp.base.upper.setConstant(inf);
  Vector<n> d0;
  for (int i = 0; i < n; ++i) {
    d0(i) = rng.uniform(-0.5, 0.5);
  }
  for (int r = 0; r < mi; ++r) {
    const double value = qp.base.Ai.row(r).dot(d0);
    qp.base.ci(r) = r % 5 == 2 ? -inf : -value - rng.uniform(0.0, 0.2);
    qp.cl(r) = r % 5 == 3 ? inf : -value + rng.uniform(0.0, 0.2);
  }
  for (int r = 0; r < me; ++r) {
    qp.base.ce(r) = -qp.base.Ae.row(r).dot(d0);
  }
  return qp;
}

using SplitQp = QpData<2 * mi>;

// The same QP with every present side as its own row Ai d + ci <= 0 (a lower side as
// -Ai d - cl <= 0); an absent side becomes the row 0 d - 1 <= 0.
SplitQp split(const TwoSidedQp& qp)
{
  SplitQp s{qp.base.H, qp.base.g, qp.base.Ae, qp.base.ce, {}, {}, qp.base.lower, qp.base.upper};
  for (int r = 0; r < mi; ++r) {
    const bool has_upper = std::isfinite(qp.base.ci(r));
    const bool has_lower = std::isfinite(qp.cl(r));
    s.Ai.row(r) = qp.base.Ai.row(r) * (has_upper ? 1.0 : 0.0);
    s.ci(r) = has_upper ? qp.base.ci(r) : -1.0;
    s.Ai.row(mi + r) = qp.base.Ai.row(r) * (has_lower ? -1.0 : 0.0);
    s.ci(mi + r) = has_lower ? -qp.cl(r) : -1.0;
  }
  return s;
}

TEST(DualActiveSetQp, TwoSidedRowsGiveTheSolutionOfTheRowsSplitInTwo)
{
  int upper_active = 0;
  int lower_active = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const TwoSidedQp qp = make_two_sided_qp(seed);
    const SplitQp reference_qp = split(qp);
    DualActiveSetQp<n, me, mi> solver;
    DualActiveSetQp<n, me, 2 * mi> reference;
    InverseFactor<decltype(solver)> solver_factor;
    ASSERT_TRUE(solver_factor.set(solver, qp.base.H));
    InverseFactor<decltype(reference)> reference_factor;
    ASSERT_TRUE(reference_factor.set(reference, qp.base.H));
    ASSERT_EQ(reference.solve(reference_qp.view(), QpOptions{}), QpStatus::solved) << "seed " << seed;
    ASSERT_EQ(solver.solve(qp.view(), QpOptions{}), QpStatus::solved) << "seed " << seed;
    EXPECT_LT((solver.d() - reference.d()).lpNorm<Eigen::Infinity>(), kKktTolerance) << "seed " << seed;
    EXPECT_LT((solver.lambda() - reference.lambda()).lpNorm<Eigen::Infinity>(), kKktTolerance) << "seed " << seed;
    // One signed multiplier per row: positive on the upper side, negative on the lower.
    const Vector<mi> mu = reference.mu().head<mi>() - reference.mu().tail<mi>();
    EXPECT_LT((solver.mu() - mu).lpNorm<Eigen::Infinity>(), kKktTolerance) << "seed " << seed;
    const Vector<n> r = qp.base.H * solver.d() + qp.base.g + qp.base.Ae.transpose() * solver.lambda() +
                        qp.base.Ai.transpose() * solver.mu();
    EXPECT_LT(r.lpNorm<Eigen::Infinity>(), kKktTolerance) << "seed " << seed;
    for (int i = 0; i < mi; ++i) {
      upper_active += solver.mu()(i) > 0.0 ? 1 : 0;
      lower_active += solver.mu()(i) < 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(upper_active, 50);  // both sides are exercised
  EXPECT_GT(lower_active, 50);
}

TEST(DualActiveSetQp, WarmStartDropsASideThatNoLongerExists)
{
  TwoSidedQp qp = make_two_sided_qp(11);
  DualActiveSetQp<n, me, mi> solver;
  InverseFactor<decltype(solver)> solver_factor;
  ASSERT_TRUE(solver_factor.set(solver, qp.base.H));
  ASSERT_EQ(solver.solve(qp.view(), QpOptions{}), QpStatus::solved);
  int row = -1;
  for (int i = 0; i < mi && row < 0; ++i) {
    row = solver.mu()(i) < 0.0 ? i : -1;
  }
  ASSERT_GE(row, 0) << "the test needs an active lower side";
  qp.cl(row) = inf;
  DualActiveSetQp<n, me, mi> cold;
  InverseFactor<decltype(cold)> cold_factor;
  ASSERT_TRUE(cold_factor.set(cold, qp.base.H));
  ASSERT_EQ(cold.solve(qp.view(), QpOptions{}), QpStatus::solved);
  QpOptions warm;
  warm.warm_start = true;
  ASSERT_EQ(solver.solve(qp.view(), warm), QpStatus::solved);
  EXPECT_LT((solver.d() - cold.d()).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_GE(solver.mu()(row), 0.0);
}

}  // namespace
