#pragma once
// The problem sets the tests and the benchmark iterate over.

#include "tests/optim/hs_problems.hpp"

#include <tuple>

namespace pkc::test::hs {

// From their standard starts these reach the published optimum.
using ReachingProblems =
    std::tuple<Rosenbrock, ExtendedRosenbrock10, Hs001, Hs002, Hs003, Hs004, Hs005, Hs006, Hs007, Hs010, Hs011, Hs012,
               Hs014, Hs015, Hs017, Hs018, Hs019, Hs021, Hs022, Hs023, Hs024, Hs027, Hs028, Hs030, Hs031, Hs032,
               Hs034, Hs035, Hs036, Hs037, Hs038, Hs039, Hs040, Hs041, Hs042, Hs043, Hs044, Hs045, Hs048, Hs051,
               Hs071, Hs076, Hs118>;

// HS016 and HS020 start outside their bounds; from the start projected onto the bounds (what
// this solver and NLopt do) the nearest KKT point is a local solution at x1 = -0.5. HS033 starts
// at x1 = x2 = 0, on a symmetry plane holding a KKT point (0, 0, 2) that is not a minimum.
// NLopt's SLSQP ends at the same points (pkc-sqp-bench).
using LocalSolutionProblems = std::tuple<Hs016, Hs020, Hs033>;

using AllProblems = decltype(std::tuple_cat(ReachingProblems{}, LocalSolutionProblems{}));

}  // namespace pkc::test::hs
