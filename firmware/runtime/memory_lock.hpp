#pragma once
// Keep the process's pages resident (mlockall) so the servo never waits for a page fault, and
// touch a stack region up front. Failing to lock (RLIMIT_MEMLOCK, no CAP_IPC_LOCK) degrades with
// a warning; the run goes on.

#include <cstddef>
#include <cstdint>

namespace pkc::firmware::linux_rt {

enum class MemoryLock : std::uint8_t { locked, not_permitted };

struct MemoryLockResult {
  MemoryLock status = MemoryLock::not_permitted;
  int error = 0;
  const char* warning = "";
};

// mlockall(MCL_CURRENT | MCL_FUTURE).
MemoryLockResult lock_memory();
void unlock_memory();

// Writes `bytes` of the calling thread's stack so its pages are mapped (and locked, after mlockall).
void prefault_stack(std::size_t bytes);

}  // namespace pkc::firmware::linux_rt
