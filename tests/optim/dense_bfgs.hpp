#pragma once
// The BFGS update written out on the matrix B, the reference the inverse-factor update and the
// damping are tested against (the solver never forms B).

#include "optim/types.hpp"

namespace pkc::test {

// B - (B s)(B s)^T / (s^T B s) + r r^T / (s^T r).
template <int n>
optim::Matrix<n, n> bfgs_updated(const optim::Matrix<n, n>& B, const optim::Vector<n>& s, const optim::Vector<n>& r)
{
  const optim::Vector<n> Bs = B * s;
  return B - Bs * Bs.transpose() / s.dot(Bs) + r * r.transpose() / s.dot(r);
}

}  // namespace pkc::test
