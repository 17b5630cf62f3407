#pragma once
// The process data the master exchanges with each CiA 402 drive every SYNC, and how it is
// mapped (CiA 301 §7.2.2 PDO; CiA 402-2 CSP objects):
//   classic CAN (8-byte frames):
//     RPDO1 0x200+id: controlword 0x6040 (u16), target position 0x607A (i32)          6 bytes
//     TPDO1 0x180+id: statusword 0x6041 (u16), position actual 0x6064 (i32)           6 bytes
//     TPDO2 0x280+id: velocity actual 0x606C (i32)                                    4 bytes
//   CAN FD (PDOs of up to 64 bytes, as CiA 1301 allows; sent with bitrate switch):
//     RPDO1: controlword, target position, velocity offset 0x60B1 (i32)  10 bytes -> 12-byte frame
//     TPDO1: statusword, position actual, velocity actual                10 bytes -> 12-byte frame
// The classic layout has no room for the velocity feed-forward; drives then derive it from the
// CSP target sequence. All PDOs are synchronous (transmission type 1): RPDO data takes effect at
// the next SYNC, TPDO data is sampled at SYNC.

#include "hal/can/can_frame.hpp"

#include <array>
#include <cstdint>

namespace pkc::hal::canopen {

enum class PdoLayout : std::uint8_t { classic, fd };

struct RpdoData {
  std::uint16_t controlword = 0;
  std::int32_t target_position = 0;  // increments
  std::int32_t velocity_offset = 0;  // increments/s (FD layout only)
};

struct TpdoData {
  std::uint16_t statusword = 0;
  std::int32_t position_actual = 0;  // increments
  std::int32_t velocity_actual = 0;  // increments/s
};

// Which parts of TpdoData a frame carried.
namespace tpdo_part {
inline constexpr std::uint8_t kStatusAndPosition = 0x01;
inline constexpr std::uint8_t kVelocity = 0x02;
inline constexpr std::uint8_t kAll = kStatusAndPosition | kVelocity;
}  // namespace tpdo_part

CanFrame encode_rpdo(PdoLayout layout, std::uint8_t node, const RpdoData& data);
// Fills the parts of `data` the frame carries and returns them in `parts`; false if the frame is
// not one of this node's TPDOs in this layout (wrong COB-ID, length or format).
bool decode_tpdo(PdoLayout layout, std::uint8_t node, const CanFrame& frame, TpdoData& data, std::uint8_t& parts);

// What the master writes over SDO to set one PDO up (CiA 301 §7.5.2.35/36 procedure).
struct PdoConfiguration {
  std::uint16_t communication_index = 0;  // 0x1400 + n / 0x1800 + n
  std::uint16_t mapping_index = 0;        // 0x1600 + n / 0x1A00 + n
  std::uint32_t cob_id = 0;               // sub 1 as written; kPdoInvalidBit set: switched off
  std::array<std::uint32_t, 4> entries{};
  std::uint8_t entry_count = 0;
};

// The RPDOs and TPDOs of a layout, in setup order; unused PDO numbers are listed as disabled.
std::array<PdoConfiguration, 4> pdo_configurations(PdoLayout layout, std::uint8_t node);

// Frames the drive sends per SYNC in this layout (1 or 2).
std::uint8_t tpdos_per_cycle(PdoLayout layout);

}  // namespace pkc::hal::canopen
