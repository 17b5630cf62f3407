#pragma once
// A CAN frame as it travels on the bus: classic CAN 2.0A/B (up to 8 data bytes) or CAN FD
// (up to 64 data bytes, ISO 11898-1:2015). Plain value type, no heap.

#include <array>
#include <cstdint>

namespace pkc::hal {

struct CanFrame {
  static constexpr std::uint8_t kClassicMaxLength = 8;
  static constexpr std::uint8_t kFdMaxLength = 64;
  static constexpr std::uint32_t kStandardIdMask = 0x7FFU;
  static constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFU;

  std::uint32_t id = 0;          // 11-bit (standard) or 29-bit (extended) identifier
  bool extended = false;         // IDE bit
  bool remote = false;           // RTR (classic CAN only)
  bool fd = false;               // FD frame format (FDF bit)
  bool bitrate_switch = false;   // BRS: data phase at the data bitrate (FD only)
  std::uint8_t length = 0;       // data length in bytes (classic 0..8, FD one of 0..8,12,16,20,24,32,48,64)
  std::array<std::uint8_t, kFdMaxLength> data{};
  std::int64_t timestamp_ns = 0; // receive (or transmit) time on the port's clock
  // Error report from the controller, not a frame on the wire (SocketCAN CAN_ERR_FLAG): id holds
  // the error class bits and data the details, as in linux/can/error.h; see can_error_frame.hpp.
  bool error = false;
  bool error_state_indicator = false;  // ESI: the transmitter was error passive (FD only)
  // Classic CAN with 8 bytes: the raw DLC 9..15 on the wire, which also means 8 bytes (Linux
  // can_frame.len8_dlc, CAN_CTRLMODE_CC_LEN8_DLC); 0 when the DLC was 8.
  std::uint8_t len8_dlc = 0;

  friend bool operator==(const CanFrame& a, const CanFrame& b)
  {
    if (a.id != b.id || a.extended != b.extended || a.remote != b.remote || a.fd != b.fd ||
        a.bitrate_switch != b.bitrate_switch || a.length != b.length || a.error != b.error ||
        a.error_state_indicator != b.error_state_indicator || a.len8_dlc != b.len8_dlc) {
      return false;
    }
    // A remote frame's length is the requested DLC; it carries no data.
    const std::uint8_t compared = a.remote ? 0 : a.length;
    for (std::uint8_t i = 0; i < compared; ++i) {
      if (a.data[i] != b.data[i]) {
        return false;
      }
    }
    return true;
  }
};

// True for the payload lengths a CAN FD frame can carry (the 16 DLC codes, ISO 11898-1:2015).
[[nodiscard]] constexpr bool is_fd_length(std::uint8_t length)
{
  return length <= 8 || length == 12 || length == 16 || length == 20 || length == 24 ||
         length == 32 || length == 48 || length == 64;
}

// True when the frame can exist on a bus (or, for error frames, in a SocketCAN error report).
[[nodiscard]] constexpr bool is_valid(const CanFrame& frame)
{
  if (frame.len8_dlc != 0 && (frame.fd || frame.error || frame.length != CanFrame::kClassicMaxLength ||
                              frame.len8_dlc < 9 || frame.len8_dlc > 15)) {
    return false;
  }
  if (frame.error) {
    return !frame.extended && !frame.remote && !frame.fd && frame.id <= CanFrame::kExtendedIdMask &&
           frame.length <= CanFrame::kClassicMaxLength;
  }
  const std::uint32_t id_mask = frame.extended ? CanFrame::kExtendedIdMask : CanFrame::kStandardIdMask;
  if (frame.id > id_mask) {
    return false;
  }
  if (frame.fd) {
    return !frame.remote && is_fd_length(frame.length);
  }
  return !frame.bitrate_switch && !frame.error_state_indicator &&
         frame.length <= CanFrame::kClassicMaxLength;
}

}  // namespace pkc::hal
