#pragma once
// Counts heap allocations made by the calling code, through a replaced global operator new
// and (outside sanitizer builds) a glibc malloc hook. Also switches Eigen's own
// EIGEN_RUNTIME_NO_MALLOC check off for the guarded scope, so either mechanism catches a slip.

#include <cstddef>

namespace pkc::test {

// Allocations (operator new and malloc family) made by any thread since program start.
std::size_t allocation_count();

// True where malloc itself is hooked; sanitizer runtimes own malloc, so only operator new is seen.
bool malloc_is_hooked();

// While alive, Eigen asserts on any dynamic allocation; allocations() reports those made in scope.
class NoHeapScope {
public:
  NoHeapScope();
  ~NoHeapScope();
  NoHeapScope(const NoHeapScope&) = delete;
  NoHeapScope& operator=(const NoHeapScope&) = delete;
  [[nodiscard]] std::size_t allocations() const;

private:
  std::size_t start_;
};

}  // namespace pkc::test
