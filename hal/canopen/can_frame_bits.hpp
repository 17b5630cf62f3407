#pragma once
// Length of a CAN frame on the wire in bits, split into the bits sent at the nominal
// (arbitration) bitrate and those sent at the data bitrate (CAN FD with BRS).
//
// Frame layouts (ISO 11898-1:2015 §10.4; field tables in Linux include/linux/can/length.h):
//   classic base:      SOF ID(11) RTR IDE r0 DLC(4) data CRC(15) | CRC-del ACK ACK-del EOF(7) IFS(3)
//   classic extended:  SOF ID(11) SRR IDE ID(18) RTR r1 r0 DLC(4) data CRC(15) | ...
//   FD base:           SOF ID(11) RRS IDE FDF res BRS | ESI DLC(4) data SBC(4) CRC(17|21) | CRC-del ...
//   FD extended:       SOF ID(11) SRR IDE ID(18) RRS FDF res BRS | ESI DLC data SBC CRC | ...
// Dynamic stuffing (a complement bit after 5 equal bits) covers SOF..CRC in classic frames and
// SOF..data in FD frames; the FD stuff count and CRC carry fixed stuff bits instead: one before
// the stuff count and one after every 4th bit, 6 with CRC-17 and 7 with CRC-21 (ISO 11898-1
// §10.5; Linux commit "can: length: fix bitstuffing count"). In FD the dynamic stuff bit that
// would follow the last data bit is replaced by the first fixed stuff bit.
// With BRS, the bits after BRS up to the CRC delimiter run at the data bitrate; this model switches
// at bit boundaries (BRS and CRC delimiter counted at the nominal rate), which overstates the time
// by less than one nominal bit per frame.

#include "hal/can/can_frame.hpp"

#include <cstdint>

namespace pkc::hal::canopen {

struct FrameBits {
  std::int32_t nominal = 0;  // bits at the nominal bitrate (including IFS)
  std::int32_t data = 0;     // bits at the data bitrate (FD frames with BRS only)
  [[nodiscard]] std::int32_t total() const { return nominal + data; }
};

enum class Stuffing : std::uint8_t {
  none,        // no stuff bits (the frame's minimum length)
  exact,       // the stuff bits of this frame's actual bit stream (classic CRC-15 computed)
  worst_case,  // the most stuff bits any payload of this id/length can produce (data and classic CRC free)
};

struct BusBitrate {
  std::uint32_t nominal_bps = 1'000'000;
  std::uint32_t data_bps = 0;  // CAN FD data phase; 0 = classic CAN only
  [[nodiscard]] bool fd() const { return data_bps != 0; }
};

// Data bytes actually sent: classic min(length, 8) (0 for remote frames), FD the next valid FD
// length >= length (12, 16, 20, 24, 32, 48, 64), the padding the controller adds.
std::uint8_t wire_data_length(const CanFrame& frame);

FrameBits frame_bits(const CanFrame& frame, Stuffing stuffing);

// Time on the bus, rounded up to whole nanoseconds.
std::int64_t frame_duration_ns(const FrameBits& bits, const BusBitrate& bitrate);

// CRC-15/CAN (poly 0x4599, init 0) over `bit_count` bits, most significant bit of bytes[0] first.
std::uint16_t can_crc15(const std::uint8_t* bytes, std::int32_t bit_count);

}  // namespace pkc::hal::canopen
