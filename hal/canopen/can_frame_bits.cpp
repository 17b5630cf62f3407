#include "hal/canopen/can_frame_bits.hpp"

#include <algorithm>
#include <array>

namespace pkc::hal::canopen {

namespace {

constexpr std::int32_t kMaxStreamBits = 64 * 8 + 64;  // data plus any header

enum class Bit : std::uint8_t { zero, one, free };

// The bit stream of a frame's dynamically stuffed region, with the phase of each bit.
struct Stream {
  std::array<Bit, kMaxStreamBits> bits{};
  std::array<bool, kMaxStreamBits> data_phase{};
  std::int32_t size = 0;
  bool in_data_phase = false;

  void push(Bit bit)
  {
    bits[static_cast<std::size_t>(size)] = bit;
    data_phase[static_cast<std::size_t>(size)] = in_data_phase;
    ++size;
  }
  void push_value(std::uint32_t value, int width)
  {
    for (int i = width - 1; i >= 0; --i) {
      push(((value >> i) & 1u) != 0 ? Bit::one : Bit::zero);
    }
  }
};

constexpr std::array<std::uint8_t, 16> kFdLengths = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

std::uint8_t fd_dlc(std::uint8_t wire_length)
{
  for (std::uint8_t dlc = 0; dlc < kFdLengths.size(); ++dlc) {
    if (kFdLengths[dlc] == wire_length) {
      return dlc;
    }
  }
  return 15;
}

struct StuffCount {
  std::int32_t nominal = 0;
  std::int32_t data = 0;
  [[nodiscard]] std::int32_t total() const { return nominal + data; }
};

// Most stuff bits over all values of the free bits (a known bit is a free bit with one choice):
// dynamic programming over (level, run length) after each bit. A stuff bit after bit i is sent in
// the phase of bit i + 1. `stuff_after_last` is false for FD (the fixed stuff bit takes its place).
StuffCount max_stuff_bits(const Stream& stream, bool stuff_after_last)
{
  struct Cell {
    bool reachable = false;
    StuffCount count;
  };
  using Table = std::array<std::array<Cell, 6>, 2>;  // [level][run length 1..5]
  Table table{};
  // Before SOF the idle bus is recessive; SOF (dominant) always starts a new run.
  table[1][1].reachable = true;
  for (std::int32_t i = 0; i < stream.size; ++i) {
    Table next{};
    const Bit bit = stream.bits[static_cast<std::size_t>(i)];
    const bool last = i + 1 == stream.size;
    const bool stuff_phase_is_data =
        last ? stream.data_phase[static_cast<std::size_t>(i)] : stream.data_phase[static_cast<std::size_t>(i + 1)];
    for (int level = 0; level < 2; ++level) {
      for (int run = 1; run <= 5; ++run) {
        const Cell& cell = table[static_cast<std::size_t>(level)][static_cast<std::size_t>(run)];
        if (!cell.reachable) {
          continue;
        }
        for (int value = 0; value < 2; ++value) {
          if (bit != Bit::free && static_cast<int>(bit) != value) {
            continue;
          }
          int new_level = value;
          int new_run = value == level ? run + 1 : 1;
          StuffCount count = cell.count;
          if (new_run == 5 && (!last || stuff_after_last)) {
            (stuff_phase_is_data ? count.data : count.nominal) += 1;
            new_level = 1 - value;
            new_run = 1;
          }
          Cell& target = next[static_cast<std::size_t>(new_level)][static_cast<std::size_t>(new_run)];
          if (!target.reachable || count.total() > target.count.total()) {
            target.reachable = true;
            target.count = count;
          }
        }
      }
    }
    table = next;
  }
  StuffCount best;
  for (const auto& row : table) {
    for (const Cell& cell : row) {
      if (cell.reachable && cell.count.total() > best.total()) {
        best = cell.count;
      }
    }
  }
  return best;
}

std::uint16_t crc15_of_stream(const Stream& stream)
{
  std::uint16_t crc = 0;
  for (std::int32_t i = 0; i < stream.size; ++i) {
    const std::uint16_t in = stream.bits[static_cast<std::size_t>(i)] == Bit::one ? 1 : 0;
    const std::uint16_t feedback = static_cast<std::uint16_t>(in ^ ((crc >> 14) & 1u));
    crc = static_cast<std::uint16_t>((crc << 1) & 0x7FFFu);
    if (feedback != 0) {
      crc ^= 0x4599u;
    }
  }
  return crc;
}

void push_identifier(Stream& stream, const CanFrame& frame, bool remote_bit)
{
  stream.push(Bit::zero);  // SOF
  if (frame.extended) {
    stream.push_value(frame.id >> 18, 11);
    stream.push(Bit::one);  // SRR
    stream.push(Bit::one);  // IDE
    stream.push_value(frame.id & 0x3FFFFu, 18);
    stream.push(remote_bit ? Bit::one : Bit::zero);  // RTR (classic) / RRS (FD)
  } else {
    stream.push_value(frame.id & 0x7FFu, 11);
    stream.push(remote_bit ? Bit::one : Bit::zero);  // RTR / RRS
    stream.push(Bit::zero);                          // IDE
  }
}

void push_data(Stream& stream, const CanFrame& frame, std::uint8_t length, Stuffing stuffing)
{
  for (std::uint8_t byte = 0; byte < length; ++byte) {
    if (stuffing == Stuffing::worst_case) {
      for (int b = 0; b < 8; ++b) {
        stream.push(Bit::free);
      }
    } else {
      // Padding bytes of an FD frame are whatever the buffer holds; CanFrame keeps them zero.
      stream.push_value(frame.data[byte], 8);
    }
  }
}

constexpr std::int32_t kTrailerBits = 1 + 1 + 1 + 7 + 3;  // CRC delimiter, ACK, ACK delimiter, EOF, IFS

}  // namespace

std::uint8_t wire_data_length(const CanFrame& frame)
{
  if (!frame.fd) {
    return frame.remote ? 0 : std::min<std::uint8_t>(frame.length, CanFrame::kClassicMaxLength);
  }
  for (const std::uint8_t length : kFdLengths) {
    if (length >= frame.length) {
      return length;
    }
  }
  return CanFrame::kFdMaxLength;
}

FrameBits frame_bits(const CanFrame& frame, Stuffing stuffing)
{
  const std::uint8_t length = wire_data_length(frame);
  Stream stream;
  FrameBits bits;
  if (!frame.fd) {
    push_identifier(stream, frame, frame.remote);
    if (frame.extended) {
      stream.push(Bit::zero);  // r1
    }
    stream.push(Bit::zero);  // r0
    // DLC 9..15 also means 8 bytes; its bits are on the wire, and they change the stuffing.
    stream.push_value(frame.len8_dlc != 0 ? frame.len8_dlc : std::min<std::uint8_t>(frame.length, 8), 4);
    push_data(stream, frame, length, stuffing);
    if (stuffing == Stuffing::worst_case) {
      for (int b = 0; b < 15; ++b) {
        stream.push(Bit::free);  // the CRC depends on the data: let it take its worst value
      }
    } else {
      stream.push_value(crc15_of_stream(stream), 15);
    }
    bits.nominal = stream.size + kTrailerBits;
    if (stuffing != Stuffing::none) {
      bits.nominal += max_stuff_bits(stream, true).total();
    }
    return bits;
  }

  push_identifier(stream, frame, false);
  stream.push(Bit::one);   // FDF
  stream.push(Bit::zero);  // res
  stream.push(frame.bitrate_switch ? Bit::one : Bit::zero);
  stream.in_data_phase = frame.bitrate_switch;
  stream.push(Bit::zero);  // ESI: error active
  stream.push_value(fd_dlc(length), 4);
  push_data(stream, frame, length, stuffing);
  std::int32_t header_nominal = 0;
  std::int32_t header_data = 0;
  for (std::int32_t i = 0; i < stream.size; ++i) {
    (stream.data_phase[static_cast<std::size_t>(i)] ? header_data : header_nominal) += 1;
  }
  const std::int32_t crc_bits = length <= 16 ? 17 : 21;
  const std::int32_t fixed_stuff_bits = 1 + (4 + crc_bits) / 4;
  const std::int32_t crc_field = 4 + crc_bits + fixed_stuff_bits;  // stuff count, CRC, fixed stuff bits
  StuffCount stuff;
  if (stuffing != Stuffing::none) {
    stuff = max_stuff_bits(stream, false);
  }
  if (frame.bitrate_switch) {
    bits.nominal = header_nominal + stuff.nominal + kTrailerBits;
    bits.data = header_data + stuff.data + crc_field;
  } else {
    bits.nominal = header_nominal + header_data + stuff.total() + crc_field + kTrailerBits;
  }
  return bits;
}

std::int64_t frame_duration_ns(const FrameBits& bits, const BusBitrate& bitrate)
{
  const auto ceil_div = [](std::int64_t a, std::int64_t b) { return (a + b - 1) / b; };
  const std::int64_t nominal_ns = ceil_div(std::int64_t{bits.nominal} * 1'000'000'000, bitrate.nominal_bps);
  if (bits.data == 0) {
    return nominal_ns;
  }
  const std::uint32_t data_bps = bitrate.fd() ? bitrate.data_bps : bitrate.nominal_bps;
  return nominal_ns + ceil_div(std::int64_t{bits.data} * 1'000'000'000, data_bps);
}

std::uint16_t can_crc15(const std::uint8_t* bytes, std::int32_t bit_count)
{
  Stream stream;
  for (std::int32_t i = 0; i < bit_count && i < kMaxStreamBits; ++i) {
    const std::uint8_t byte = bytes[i / 8];
    stream.push(((byte >> (7 - i % 8)) & 1u) != 0 ? Bit::one : Bit::zero);
  }
  return crc15_of_stream(stream);
}

}  // namespace pkc::hal::canopen
