#pragma once
// The constant description of a CANopen drive network: its buses, each joint's drive, the
// cycle. Model data only (no state), so it can be constexpr.

#include "hal/canopen/can_frame_bits.hpp"
#include "hal/canopen/joint_scale.hpp"
#include "hal/canopen/pdo_layout.hpp"

#include <cstdint>

namespace pkc::hal::canopen {

inline constexpr std::size_t kMaxBuses = 4;

struct BusConfig {
  const char* name = "can0";
  BusBitrate bitrate;
  [[nodiscard]] PdoLayout layout() const { return bitrate.fd() ? PdoLayout::fd : PdoLayout::classic; }
};

struct DriveConfig {
  std::uint8_t node_id = 1;
  std::uint8_t bus = 0;  // index into the bus list
  JointScale scale;
};

struct CycleTiming {
  std::int64_t cycle_ns = 1'000'000;           // SYNC period = CSP interpolation period
  std::uint16_t heartbeat_period_ms = 10;      // written to each drive's 0x1017
  std::int64_t heartbeat_timeout_ns = 25'000'000;  // consumer: > 2 producer periods
  std::int64_t sdo_timeout_ns = 20'000'000;
  std::uint8_t sdo_attempts = 3;               // requests per setup step before sdo_timeout
  std::int64_t boot_timeout_ns = 500'000'000;  // per attempt; NMT reset node after each
  std::uint8_t boot_attempts = 3;
  std::uint8_t pdo_miss_limit = 3;             // consecutive cycles without TPDO -> fault
};

}  // namespace pkc::hal::canopen
