#include "firmware/runtime/realtime_thread.hpp"

#include "firmware/runtime/memory_lock.hpp"

#include <cerrno>
#include <pthread.h>
#include <sched.h>

namespace pkc::firmware::linux_rt {

RealtimeThread::~RealtimeThread() { join(); }

void* RealtimeThread::trampoline(void* self)
{
  auto* thread = static_cast<RealtimeThread*>(self);
  prefault_stack(thread->prefault_bytes_);
  thread->body_(thread->context_);
  return nullptr;
}

ThreadStartResult RealtimeThread::start(const RealtimeThreadConfig& config, void (*body)(void*), void* context)
{
  ThreadStartResult result;
  if (running_) {
    result.error = EBUSY;
    result.warning = "thread already running";
    return result;
  }
  body_ = body;
  context_ = context;
  prefault_bytes_ = config.prefault_bytes < config.stack_bytes / 4 ? config.prefault_bytes : config.stack_bytes / 4;

  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, config.stack_bytes);
  int rc = 0;
  bool run_unprivileged = !config.realtime;
  if (config.realtime) {
    // Explicit scheduling: without PTHREAD_EXPLICIT_SCHED the new thread inherits the creator's
    // policy and the SCHED_FIFO request is silently ignored (pthread_attr_setinheritsched(3)).
    pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
    sched_param param{};
    param.sched_priority = config.priority;
    rc = pthread_attr_setschedparam(&attr, &param);
    if (rc == 0) {
      rc = pthread_create(&thread_, &attr, &RealtimeThread::trampoline, this);
    }
    if (rc == EINVAL) {
      pthread_attr_destroy(&attr);
      result.error = rc;
      result.warning = "invalid SCHED_FIFO priority or thread attributes";
      return result;
    }
    run_unprivileged = rc == EPERM;
    result.fifo = rc == 0;
  }
  result.status = ThreadStart::realtime;
  if (run_unprivileged) {
    result.status = ThreadStart::degraded;
    result.error = rc;
    result.warning = config.realtime ? "SCHED_FIFO not permitted (needs CAP_SYS_NICE or RLIMIT_RTPRIO): running "
                                       "under SCHED_OTHER, deadlines are not guaranteed"
                                     : "SCHED_FIFO not requested: running under SCHED_OTHER";
    pthread_attr_setinheritsched(&attr, PTHREAD_INHERIT_SCHED);
    rc = pthread_create(&thread_, &attr, &RealtimeThread::trampoline, this);
  }
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    result.status = ThreadStart::failed;
    result.error = rc;
    result.warning = "pthread_create failed";
    return result;
  }
  running_ = true;
  pthread_setname_np(thread_, config.name);
  if (config.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(config.cpu, &set);
    const int pin = pthread_setaffinity_np(thread_, sizeof(set), &set);
    if (pin != 0 && result.status == ThreadStart::realtime) {
      result.status = ThreadStart::degraded;
      result.error = pin;
      result.warning = "CPU pinning refused: running unpinned";
    }
  }
  return result;
}

void RealtimeThread::join()
{
  if (running_) {
    pthread_join(thread_, nullptr);
    running_ = false;
  }
}

}  // namespace pkc::firmware::linux_rt
