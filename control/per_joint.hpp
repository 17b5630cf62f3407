#pragma once
// One value per joint (e.g. dJ/dq_i for i = 1..N). A thin std::array wrapper indexed by int whose
// size is an int template parameter, so N deduces alongside Eigen's int-sized matrices.

#include <array>
#include <cstddef>

namespace pkc {

template <typename T, int N>
struct PerJoint {
  std::array<T, static_cast<std::size_t>(N)> items;

  T& operator[](int i) { return items[static_cast<std::size_t>(i)]; }
  const T& operator[](int i) const { return items[static_cast<std::size_t>(i)]; }
};

}  // namespace pkc
