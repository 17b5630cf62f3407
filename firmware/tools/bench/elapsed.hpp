#pragma once
// Wall time of one piece of benchmark work on the steady (monotonic) clock, in the unit its
// table prints: every timing of pkc-bench starts with BenchClock::now() and ends here.

#include <chrono>
#include <ratio>

namespace pkc::bench {

using BenchClock = std::chrono::steady_clock;

template <typename Unit = std::ratio<1>>
double elapsed_since(BenchClock::time_point t0)
{
  return std::chrono::duration<double, Unit>(BenchClock::now() - t0).count();
}

inline double seconds_since(BenchClock::time_point t0) { return elapsed_since(t0); }
inline double ms_since(BenchClock::time_point t0) { return elapsed_since<std::milli>(t0); }
inline double us_since(BenchClock::time_point t0) { return elapsed_since<std::micro>(t0); }

}  // namespace pkc::bench
