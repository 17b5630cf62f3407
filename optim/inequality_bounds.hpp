#pragma once
// Two-sided inequality rows. A problem may state lower <= g(x) <= upper, with +-infinity for an
// absent side (Ipopt's g_L, g_U), by providing
//   void inequality_bounds(Vector<ni>& lower, Vector<ni>& upper) const;   (lower < upper)
// Without it every row reads g(x) <= 0. A range costs one row instead of two: half the
// Jacobian, half of what the QP scans per active-set change.

#include "optim/types.hpp"

#include <limits>

namespace pkc::optim {

template <typename P>
concept HasInequalityBounds = requires(const P& p, Vector<P::num_inequality>& lower, Vector<P::num_inequality>& upper) {
  p.inequality_bounds(lower, upper);
};

template <typename P>
void inequality_bounds_of(const P& problem, Vector<P::num_inequality>& lower, Vector<P::num_inequality>& upper)
{
  if constexpr (HasInequalityBounds<P>) {
    problem.inequality_bounds(lower, upper);
  } else {
    lower.setConstant(-std::numeric_limits<double>::infinity());
    upper.setZero();
  }
}

}  // namespace pkc::optim
