#pragma once
// A thread for one executive task on Linux: SCHED_FIFO at a given priority, optionally pinned
// to one CPU, its stack prefaulted. Without permission for real-time scheduling (no
// CAP_SYS_NICE, RLIMIT_RTPRIO 0: pthread_create fails with EPERM) or for the CPU it degrades to
// the default policy, with a warning in the result instead of failing the run. Invalid scheduling
// attributes (EINVAL) are a configuration error and fail.

#include <cstddef>
#include <cstdint>
#include <pthread.h>

namespace pkc::firmware::linux_rt {

struct RealtimeThreadConfig {
  const char* name = "pkc";         // at most 15 characters (pthread_setname_np)
  int priority = 80;                // SCHED_FIFO priority 1..99
  int cpu = -1;                     // pin to this CPU; -1: no pinning
  std::size_t stack_bytes = 256 * 1024;
  std::size_t prefault_bytes = 64 * 1024;  // touched at thread start so the loop takes no page faults
  bool realtime = true;             // false: the default policy without asking for SCHED_FIFO
};

enum class ThreadStart : std::uint8_t {
  realtime,          // SCHED_FIFO (and pinned, if asked)
  degraded,          // running, but under SCHED_OTHER or unpinned; see warning
  failed,            // not running
};

struct ThreadStartResult {
  ThreadStart status = ThreadStart::failed;
  int error = 0;                    // errno of the first refused request
  const char* warning = "";         // static text; empty when realtime
  bool fifo = false;                // running under SCHED_FIFO at the configured priority
};

class RealtimeThread {
public:
  RealtimeThread() = default;
  RealtimeThread(const RealtimeThread&) = delete;
  RealtimeThread& operator=(const RealtimeThread&) = delete;
  ~RealtimeThread();

  // Runs body(context) on the new thread.
  ThreadStartResult start(const RealtimeThreadConfig& config, void (*body)(void*), void* context);
  void join();

private:
  static void* trampoline(void* self);

  pthread_t thread_{};
  bool running_ = false;
  void (*body_)(void*) = nullptr;
  void* context_ = nullptr;
  std::size_t prefault_bytes_ = 0;
};

}  // namespace pkc::firmware::linux_rt
