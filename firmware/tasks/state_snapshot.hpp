#pragma once
// What the servo hands the MPC after every tick (through a TripleBuffer): the command state and
// which control the servo is applying, so the MPC can predict the state at the next plan's start.

#include "firmware/tasks/command_integrator.hpp"

#include <cstdint>

namespace pkc::firmware {

enum class ServoMode : std::uint8_t {
  plan,      // interpolating the active plan (seed eq. 11a)
  asc,       // no plan covers now: the local ASC law (RMRC when its gain is 0)
  stopping,  // controlled stop in progress
  stopped,   // standstill after a controlled stop, holding
};

enum class StopReason : std::uint8_t {
  none,
  non_finite,           // a non-finite measurement, plan value or computed command
  joint_out_of_limits,  // a joint reading beyond its limit (plus margin)
  following_error,      // |q_measured - q_commanded| above the threshold
  overspeed,            // a measured joint speed above its limit (plus margin)
  stale_plan,           // MPC plans expected but none has covered now for too long
  hal_fault,            // a joint reports a fault or is no longer enabled
  singular,             // J J^T of the commanded configuration cannot be factored: no J#, no IK step
  overrun,              // the servo fell further behind its schedule than the executive tolerates
};

template <int N>
struct StateSnapshot {
  std::int64_t t_ns = 0;           // time at which `command` holds (the tick's time + h_RT)
  JointCommand<N> command;         // the target just written
  ServoMode mode = ServoMode::asc;
  std::uint64_t tick = 0;
  std::uint32_t servo_epoch = 0;   // controlled stops begun so far; plans carry the epoch they were predicted in
};

}  // namespace pkc::firmware
