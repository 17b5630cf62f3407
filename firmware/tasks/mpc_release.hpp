#pragma once
// What an MPC release did (MpcTask::release), for the executive backends.

#include <cstdint>

namespace pkc::firmware {

enum class MpcRelease : std::uint8_t {
  started,              // a new job started
  skipped_busy,         // the previous job is still running past its deadline: release skipped
  aborted_and_started,  // the previous job was still running a major frame late: aborted, new job started
  servo_stopped,        // the servo is stopping or stopped: no job
  aborted_servo_stopped, // the previous job was aborted as above, and the servo is stopping: no new job
};

// Whether the release ended a job before it completed: its time, release to abort, is a cycle of
// its own in the backends' statistics.
[[nodiscard]] constexpr bool aborted_a_job(MpcRelease r)
{
  return r == MpcRelease::aborted_and_started || r == MpcRelease::aborted_servo_stopped;
}

}  // namespace pkc::firmware
