#pragma once
// The task trajectory on the executive's clock: trajectory time 0 is epoch_ns. Shared by the
// servo, the MPC's state prediction and the planners, so all of them see the same w_d(t).

#include "control/trajectory/task_reference.hpp"

#include <cstdint>

namespace pkc::firmware {

template <int M, typename Trajectory>
struct TimedReference {
  const Trajectory* trajectory = nullptr;
  std::int64_t epoch_ns = 0;

  [[nodiscard]] TaskReference<M> at(std::int64_t t_ns) const
  {
    return trajectory->at(static_cast<double>(t_ns - epoch_ns) * 1e-9);
  }
};

}  // namespace pkc::firmware
