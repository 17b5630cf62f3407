#pragma once
// Host execution-time source for the executives: CLOCK_MONOTONIC through std::chrono::steady_clock.

#include <chrono>
#include <cstdint>

namespace pkc::firmware {

struct SteadyStopwatch {
  [[nodiscard]] std::int64_t now_ns() const
  {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

}  // namespace pkc::firmware
