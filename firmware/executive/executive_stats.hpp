#pragma once
// Per-task execution-time statistics and the servo's overruns, kept by an executive backend.

#include "firmware/executive/execution_stats.hpp"
#include "firmware/executive/overrun_log.hpp"

#include <cstdint>

namespace pkc::firmware {

struct ExecutiveStats {
  ExecutionStats servo;       // per servo tick
  ExecutionStats mpc_slice;   // per MPC slice (deterministic: one per minor frame with MPC work)
  ExecutionStats mpc_cycle;   // per MPC job, release to completion (or abort), summed over its slices
  OverrunLog<64> servo_overruns;
  std::uint64_t minor_frames = 0;
  std::uint64_t mpc_work_units = 0;
};

}  // namespace pkc::firmware
