#pragma once
// What an MPC release did (MpcTask::release), for the executive backends.

#include <cstdint>

namespace pkc::firmware {

enum class MpcRelease : std::uint8_t {
  started,              // a new job started
  skipped_busy,         // the previous job is still running past its deadline: release skipped
  aborted_and_started,  // the previous job was still running a major frame late: aborted, new job started
  servo_stopped,        // the servo is stopping or stopped: no job
};

}  // namespace pkc::firmware
