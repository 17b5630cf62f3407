#pragma once
// A problem's one-pass evaluate_functions_and_gradients must return, bit for bit, what
// evaluate_functions followed by evaluate_gradients return: the SQP uses either, and
// determinism across them is part of the contract (optim/combined_evaluation.hpp).

#include "optim/combined_evaluation.hpp"
#include "optim/types.hpp"
#include "tests/support/nlp_evaluation.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace pkc::test {

template <typename Problem>
void expect_one_pass_equals_two(Problem& p, const optim::Vector<Problem::num_variables>& x)
{
  static_assert(optim::HasCombinedEvaluation<Problem>);
  // Distinct garbage in both, so that an entry one path leaves unwritten cannot match.
  auto two = std::make_unique<NlpEvaluation<Problem>>();
  auto one = std::make_unique<NlpEvaluation<Problem>>();
  two->dc.setConstant(1.0);
  two->dg.setConstant(1.0);
  one->dc.setConstant(-1.0);
  one->dg.setConstant(-1.0);
  ASSERT_TRUE(two->functions(p, x));
  ASSERT_TRUE(two->gradients(p, x));
  ASSERT_TRUE(one->one_pass(p, x));
  EXPECT_EQ(one->f, two->f);
  EXPECT_TRUE((one->c.array() == two->c.array()).all());
  EXPECT_TRUE((one->g.array() == two->g.array()).all());
  EXPECT_TRUE((one->grad.array() == two->grad.array()).all());
  EXPECT_TRUE((one->dc.array() == two->dc.array()).all());
  EXPECT_TRUE((one->dg.array() == two->dg.array()).all());
}

}  // namespace pkc::test
