#include "firmware/runtime/memory_lock.hpp"

#include <alloca.h>
#include <cerrno>
#include <sys/mman.h>

namespace pkc::firmware::linux_rt {

MemoryLockResult lock_memory()
{
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    return MemoryLockResult{MemoryLock::locked, 0, ""};
  }
  const int error = errno;
  return MemoryLockResult{MemoryLock::not_permitted, error,
                          "mlockall failed (RLIMIT_MEMLOCK or CAP_IPC_LOCK): pages may fault during the run"};
}

void unlock_memory() { munlockall(); }

void prefault_stack(std::size_t bytes)
{
  // alloca: one frame of exactly `bytes` below the caller, released when this function returns.
  auto* region = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) {
    region[i] = 0;
  }
}

}  // namespace pkc::firmware::linux_rt
