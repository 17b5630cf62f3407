#pragma once
// Emergency object (CiA 301 v4.2 §7.2.7): COB-ID 0x80 + id, 8 bytes: error code (u16, little
// endian), error register (0x1001), 5 manufacturer-specific bytes. Error code 0x0000 means
// "error reset or no error". Codes used here: CiA 301 Table 21 / CiA 402-2 Annex (0x4210 excess
// temperature device, 0x8611 following error, 0x8130 life guard / heartbeat error).

#include "hal/can/can_frame.hpp"

#include <array>
#include <cstdint>

namespace pkc::hal::canopen {

namespace emcy_code {
inline constexpr std::uint16_t kNoError = 0x0000;
inline constexpr std::uint16_t kGeneric = 0x1000;
inline constexpr std::uint16_t kOverTemperatureDevice = 0x4210;
inline constexpr std::uint16_t kHeartbeat = 0x8130;
inline constexpr std::uint16_t kFollowingError = 0x8611;
}  // namespace emcy_code

// Error register 0x1001 bits (CiA 301 Table 47).
namespace error_register {
inline constexpr std::uint8_t kGeneric = 0x01;
inline constexpr std::uint8_t kCurrent = 0x02;
inline constexpr std::uint8_t kVoltage = 0x04;
inline constexpr std::uint8_t kTemperature = 0x08;
inline constexpr std::uint8_t kCommunication = 0x10;
}  // namespace error_register

struct Emergency {
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> manufacturer{};
};

CanFrame encode_emcy(std::uint8_t node, const Emergency& emergency);
// False for anything that is not an 8-byte EMCY from nodes 1..127 (SYNC shares 0x080).
bool decode_emcy(const CanFrame& frame, std::uint8_t& node, Emergency& emergency);

}  // namespace pkc::hal::canopen
