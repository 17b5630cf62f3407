#pragma once
// Object dictionary indices the master configures and maps (CiA 301 communication area,
// CiA 402 drive profile area). Sources: CiA 301 v4.2 §7.5 (0x1000..0x1A00), CiA 402-2 /
// IEC 61800-7-201 object list (0x6040..0x60C2), cross-checked with the Beckhoff AX8000 object
// descriptions ("6040 Controlword", "6041 Statusword") and CANopenNode's CiA 402 example OD.

#include <cstdint>

namespace pkc::hal::canopen::od {

inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kSyncCobId = 0x1005;
inline constexpr std::uint16_t kProducerHeartbeatTime = 0x1017;  // u16, ms
inline constexpr std::uint16_t kRpdoCommunication = 0x1400;     // + n for RPDO n+1
inline constexpr std::uint16_t kRpdoMapping = 0x1600;
inline constexpr std::uint16_t kTpdoCommunication = 0x1800;
inline constexpr std::uint16_t kTpdoMapping = 0x1A00;

inline constexpr std::uint16_t kControlword = 0x6040;             // u16
inline constexpr std::uint16_t kStatusword = 0x6041;              // u16
inline constexpr std::uint16_t kModesOfOperation = 0x6060;        // i8
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061; // i8
inline constexpr std::uint16_t kPositionActual = 0x6064;          // i32, increments
inline constexpr std::uint16_t kFollowingErrorWindow = 0x6065;    // u32, increments
inline constexpr std::uint16_t kVelocityActual = 0x606C;          // i32, increments/s
inline constexpr std::uint16_t kTargetPosition = 0x607A;          // i32, increments
inline constexpr std::uint16_t kVelocityOffset = 0x60B1;          // i32, increments/s (CSP feed-forward)
inline constexpr std::uint16_t kInterpolationTimePeriod = 0x60C2; // sub 1 u8 value, sub 2 i8 power of ten (s)

// 0x6060 value for Cyclic Synchronous Position mode (CiA 402-2 §8.4.1).
inline constexpr std::int8_t kModeCyclicSynchronousPosition = 8;
// 0x1000 of a CiA 402 servo drive: profile 0x0192 (= 402), additional information 0x0002 (servo).
inline constexpr std::uint32_t kDeviceTypeServoDrive = 0x00020192;
// PDO communication sub 2 (transmission type): 1 = synchronous, every SYNC (CiA 301 Table 72).
inline constexpr std::uint8_t kTransmissionSynchronousEverySync = 1;

// A PDO mapping entry: index (16 bits), subindex (8 bits), length in bits (8 bits), CiA 301 §7.5.2.36.
constexpr std::uint32_t mapping_entry(std::uint16_t index, std::uint8_t subindex, std::uint8_t bits)
{
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(subindex) << 8) | bits;
}

}  // namespace pkc::hal::canopen::od
