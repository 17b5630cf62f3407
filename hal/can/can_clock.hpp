#pragma once
// Time sources for the recorder and the replay port: a virtual clock the caller advances
// (simulation, replay, tests) and the host's realtime clock (the clock SocketCAN stamps with).

#include <cstdint>
#include <ctime>
#include <functional>

namespace pkc::hal {

// Nanoseconds on some clock; the recorder and replay port call it once per frame.
using CanClock = std::function<std::int64_t()>;

class VirtualClock {
public:
  [[nodiscard]] std::int64_t now_ns() const { return now_ns_; }
  void set(std::int64_t now_ns) { now_ns_ = now_ns; }
  void advance(std::int64_t dt_ns) { now_ns_ += dt_ns; }
  // A CanClock that reads this clock; the clock must outlive every port given it.
  [[nodiscard]] CanClock source() const
  {
    return [this] { return now_ns_; };
  }

private:
  std::int64_t now_ns_ = 0;
};

// CLOCK_REALTIME, the base of SO_TIMESTAMPNS kernel receive stamps and of candump logs.
[[nodiscard]] inline std::int64_t realtime_now_ns()
{
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace pkc::hal
