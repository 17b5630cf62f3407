#pragma once
// Where the executive reads execution times from. Only statistics depend on it, never the
// schedule or any output, so the deterministic backend stays bit-exact whatever it measures.
// Hosts use firmware/runtime/steady_stopwatch.hpp; a target without a cycle counter yet uses
// NullStopwatch (every duration reads 0).

#include <concepts>
#include <cstdint>

namespace pkc::firmware {

template <typename S>
concept Stopwatch = requires(const S& s) {
  { s.now_ns() } -> std::same_as<std::int64_t>;
};

struct NullStopwatch {
  [[nodiscard]] std::int64_t now_ns() const { return 0; }
};

}  // namespace pkc::firmware
