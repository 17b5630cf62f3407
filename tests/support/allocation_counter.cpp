#include "tests/support/allocation_counter.hpp"

#include <Eigen/Core>

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PKC_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define PKC_SANITIZED 1
#endif
#endif

namespace {
std::atomic<std::size_t> g_allocations{0};
}

#if !defined(PKC_SANITIZED)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);

void* malloc(std::size_t size)
{
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size)
{
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size)
{
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
}
#endif

void* operator new(std::size_t size)
{
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace pkc::test {

std::size_t allocation_count() { return g_allocations.load(std::memory_order_relaxed); }

bool malloc_is_hooked()
{
#if defined(PKC_SANITIZED)
  return false;
#else
  return true;
#endif
}

NoHeapScope::NoHeapScope() : start_(allocation_count())
{
  Eigen::internal::set_is_malloc_allowed(false);
}

NoHeapScope::~NoHeapScope() { Eigen::internal::set_is_malloc_allowed(true); }

std::size_t NoHeapScope::allocations() const { return allocation_count() - start_; }

}  // namespace pkc::test
