#pragma once
// Frame overruns: which task, in which frame, by how much. Fixed-size ring; the total never wraps.

#include "firmware/executive/schedule.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace pkc::firmware {

struct Overrun {
  TaskId task = TaskId::servo;
  std::int64_t frame = 0;   // servo: minor frame index; MPC: MPC cycle (major frame) index
  std::int64_t by_ns = 0;   // execution past the budget (servo) or completion past the deadline (MPC)
  bool aborted = false;     // MPC job abandoned rather than completed late
};

template <std::size_t Capacity>
class OverrunLog {
public:
  void record(const Overrun& overrun)
  {
    ring_[total_ % Capacity] = overrun;
    ++total_;
  }
  [[nodiscard]] std::size_t total() const { return total_; }
  [[nodiscard]] std::size_t size() const { return total_ < Capacity ? total_ : Capacity; }
  [[nodiscard]] const Overrun& operator[](std::size_t i) const { return ring_[(total_ - size() + i) % Capacity]; }

private:
  std::array<Overrun, Capacity> ring_{};
  std::size_t total_ = 0;
};

}  // namespace pkc::firmware
