// The SQP on the Hock-Schittkowski collection: every problem from its published starting point
// to its published optimum.

#include "optim/sqp_solver.hpp"
#include "tests/optim/hs_problem_list.hpp"
#include "tests/support/gradient_check.hpp"
#include "tests/support/nlp_evaluation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <tuple>

namespace {

using namespace pkc;

template <typename T>
struct TupleToTypes;
template <typename... Ts>
struct TupleToTypes<std::tuple<Ts...>> {
  using type = ::testing::Types<Ts...>;
};
using AllProblems = TupleToTypes<test::hs::AllProblems>::type;
using ReachingProblems = TupleToTypes<test::hs::ReachingProblems>::type;
using LocalSolutionProblems = TupleToTypes<test::hs::LocalSolutionProblems>::type;

struct ProblemName {
  template <typename P>
  static std::string GetName(int) { return P::name; }
};

template <typename P>
class HsCollection : public ::testing::Test {};
TYPED_TEST_SUITE(HsCollection, AllProblems, ProblemName);
template <typename P>
class HsOptimum : public ::testing::Test {};
TYPED_TEST_SUITE(HsOptimum, ReachingProblems, ProblemName);
template <typename P>
class HsLocalSolution : public ::testing::Test {};
TYPED_TEST_SUITE(HsLocalSolution, LocalSolutionProblems, ProblemName);

// Acceptance of issue 3: objective to a relative 1e-6 and solution to 1e-4 (relative to
// max(1, |value|) so that zero optima are compared absolutely). The published figures carry
// 7 to 10 significant digits, so 1e-6 is above their rounding.
constexpr double kObjectiveTolerance = 1e-6;
constexpr double kSolutionTolerance = 1e-4;

TYPED_TEST(HsOptimum, ReachesPublishedOptimumFromStandardStart)
{
  using P = TypeParam;
  P problem;
  // The solver's buffers are large for the big instances: heap here, static storage on target.
  auto solver = std::make_unique<optim::SqpSolver<P>>(optim::SqpSettings{});
  const optim::SolveStatus status = solver->solve(problem, P::start());
  ASSERT_EQ(status, optim::SolveStatus::converged)
      << "iterations " << solver->report().iterations << " stationarity " << solver->report().stationarity
      << " feasibility " << solver->report().feasibility;
  EXPECT_LE(std::abs(solver->objective() - P::optimum), kObjectiveTolerance * std::max(1.0, std::abs(P::optimum)))
      << "f = " << solver->objective();
  const auto x_star = P::solution();
  for (int i = 0; i < P::num_variables; ++i) {
    EXPECT_LE(std::abs(solver->x()(i) - x_star(i)), kSolutionTolerance * std::max(1.0, std::abs(x_star(i))))
        << "x(" << i << ") = " << solver->x()(i);
  }
}

// No global-optimum claim from these starts: the solve ends cleanly at a feasible KKT point,
// which cannot lie below the published global optimum.
TYPED_TEST(HsLocalSolution, ConvergesToAFeasibleKktPointFromTheProjectedStart)
{
  using P = TypeParam;
  P problem;
  auto solver = std::make_unique<optim::SqpSolver<P>>(optim::SqpSettings{});
  ASSERT_EQ(solver->solve(problem, P::start()), optim::SolveStatus::converged);
  EXPECT_LE(solver->report().feasibility, optim::SqpSettings{}.feasibility_tolerance);
  EXPECT_GE(solver->objective(), P::optimum - kObjectiveTolerance * std::max(1.0, std::abs(P::optimum)));
}

// The problem set itself: analytic derivatives against central differences at the start and at
// the solution. Central differences with step 1e-6 have truncation error ~1e-12 |f'''| and
// round-off ~1e-10 |f|; 1e-6 relative leaves margin for the cubic and exponential terms.
TYPED_TEST(HsCollection, AnalyticDerivativesMatchCentralDifferences)
{
  using P = TypeParam;
  constexpr int nx = P::num_variables;
  constexpr int ne = P::num_equality;
  constexpr int ni = P::num_inequality;
  P problem;
  for (const auto& x : {P::start(), P::solution()}) {
    test::NlpEvaluation<P> at;
    ASSERT_TRUE(at.functions(problem, x));
    ASSERT_TRUE(at.gradients(problem, x));
    const auto grad_fd = test::central_difference_gradient<nx>(
        [&](const optim::Vector<nx>& y) {
          double fy = 0.0;
          optim::Vector<ne> cy;
          optim::Vector<ni> gy;
          problem.evaluate_functions(y, fy, cy, gy);
          return fy;
        },
        x);
    EXPECT_LT(test::relative_error(at.grad, grad_fd), 1e-6);
    if constexpr (ne > 0) {
      const auto dc_fd = test::central_difference_jacobian<ne, nx>(
          [&](const optim::Vector<nx>& y, optim::Vector<ne>& out) {
            double fy = 0.0;
            optim::Vector<ni> gy;
            problem.evaluate_functions(y, fy, out, gy);
          },
          x);
      EXPECT_LT(test::relative_error(at.dc, dc_fd), 1e-6);
    }
    if constexpr (ni > 0) {
      const auto dg_fd = test::central_difference_jacobian<ni, nx>(
          [&](const optim::Vector<nx>& y, optim::Vector<ni>& out) {
            double fy = 0.0;
            optim::Vector<ne> cy;
            problem.evaluate_functions(y, fy, cy, out);
          },
          x);
      EXPECT_LT(test::relative_error(at.dg, dg_fd), 1e-6);
    }
  }
}

}  // namespace
