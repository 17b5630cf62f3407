#pragma once
// NMT node control, SYNC and heartbeat frames (CiA 301 v4.2 §7.2.8.3): NMT is COB-ID 0 with
// [command specifier, node id]; heartbeat is 0x700 + id with one byte, the node's NMT state
// (0 is the boot-up message). Command and state values as in CiA 301 Tables 80/81, listed by
// e.g. the schunk_canopen_driver NMT docs and canopen-rs `NmtState`.

#include "hal/can/can_frame.hpp"

#include <cstdint>

namespace pkc::hal::canopen {

enum class NmtCommand : std::uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};

enum class NmtState : std::uint8_t {
  boot_up = 0x00,
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F,
};

// node 0 addresses every node.
CanFrame encode_nmt(NmtCommand command, std::uint8_t node);
bool decode_nmt(const CanFrame& frame, NmtCommand& command, std::uint8_t& node);

CanFrame encode_sync();
bool is_sync(const CanFrame& frame);

CanFrame encode_heartbeat(std::uint8_t node, NmtState state);
bool decode_heartbeat(const CanFrame& frame, std::uint8_t& node, NmtState& state);

}  // namespace pkc::hal::canopen
