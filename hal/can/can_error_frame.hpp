#pragma once
// Decodes a SocketCAN error report (CanFrame::error) into a port's CanPortStatus, so a live
// SocketCAN port and a replayed log report bus-off, error passive/warning and overflows alike.

#include "hal/can/can_frame.hpp"
#include "hal/can/can_port.hpp"

#include <cstdint>

namespace pkc::hal {

// Error classes (CanFrame::id of an error frame) and details, from linux/can/error.h.
namespace can_error {
inline constexpr std::uint32_t kFlag = 0x20000000U;  // CAN_ERR_FLAG (linux/can.h)
inline constexpr std::uint32_t kTxTimeout = 0x001U;
inline constexpr std::uint32_t kLostArbitration = 0x002U;
inline constexpr std::uint32_t kController = 0x004U;   // details in data[1]
inline constexpr std::uint32_t kProtocol = 0x008U;     // details in data[2..3]
inline constexpr std::uint32_t kTransceiver = 0x010U;  // details in data[4]
inline constexpr std::uint32_t kNoAck = 0x020U;
inline constexpr std::uint32_t kBusOff = 0x040U;
inline constexpr std::uint32_t kBusError = 0x080U;
inline constexpr std::uint32_t kRestarted = 0x100U;
inline constexpr std::uint32_t kCounters = 0x200U;     // data[6] = TEC, data[7] = REC are valid

inline constexpr std::uint8_t kControllerRxOverflow = 0x01U;
inline constexpr std::uint8_t kControllerTxOverflow = 0x02U;
inline constexpr std::uint8_t kControllerRxWarning = 0x04U;
inline constexpr std::uint8_t kControllerTxWarning = 0x08U;
inline constexpr std::uint8_t kControllerRxPassive = 0x10U;
inline constexpr std::uint8_t kControllerTxPassive = 0x20U;
inline constexpr std::uint8_t kControllerActive = 0x40U;
inline constexpr std::uint8_t kProtocolActive = 0x40U;   // CAN_ERR_PROT_ACTIVE in data[2]
inline constexpr std::uint8_t kErrorFrameLength = 8;     // CAN_ERR_DLC
}  // namespace can_error

// Updates state, counters and error counts from one error frame; ignores non-error frames.
void apply_error_frame(const CanFrame& error_frame, CanPortStatus& status);

}  // namespace pkc::hal
