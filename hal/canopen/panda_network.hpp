#pragma once
// Default drive network of the 7-DoF Franka Panda reference arm, used by the loopback
// simulation and the demo. Choice (figures in docs/hal.md, checked by BusLoad tests):
// two CAN FD buses at 1 Mbit/s arbitration / 5 Mbit/s data phase, SYNC at the 1 kHz servo rate,
// joints 1-4 on bus 0 and joints 5-7 on bus 1. One classic 1 Mbit/s bus carries only 2 drives at
// 1 kHz, one CAN FD bus carries 7 drives only above the 80 % budget.
// Encoders: 2^20 increments per motor revolution (20-bit absolute), gear ratio 100, node ids 1-7.

#include "hal/canopen/network_config.hpp"

#include <array>

namespace pkc::hal::canopen {

inline constexpr std::size_t kPandaJoints = 7;

inline constexpr std::array<BusConfig, 2> kPandaBuses = {
    BusConfig{"can0", BusBitrate{1'000'000, 5'000'000}},
    BusConfig{"can1", BusBitrate{1'000'000, 5'000'000}},
};

inline constexpr JointScale kPandaJointScale{1 << 20, 100.0, 1, 0.0};

inline constexpr std::array<DriveConfig, kPandaJoints> kPandaDrives = {
    DriveConfig{1, 0, kPandaJointScale}, DriveConfig{2, 0, kPandaJointScale}, DriveConfig{3, 0, kPandaJointScale},
    DriveConfig{4, 0, kPandaJointScale}, DriveConfig{5, 1, kPandaJointScale}, DriveConfig{6, 1, kPandaJointScale},
    DriveConfig{7, 1, kPandaJointScale},
};

inline constexpr CycleTiming kPandaTiming{};

}  // namespace pkc::hal::canopen
