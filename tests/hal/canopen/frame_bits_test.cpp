#include "hal/canopen/can_frame_bits.hpp"

#include <gtest/gtest.h>

#include <random>

namespace pkc::hal::canopen {
namespace {

CanFrame frame(std::uint32_t id, std::uint8_t length, bool extended = false, bool fd = false, bool brs = false)
{
  CanFrame f;
  f.id = id;
  f.length = length;
  f.extended = extended;
  f.fd = fd;
  f.bitrate_switch = brs;
  return f;
}

TEST(CanCrc15, MatchesTheCatalogueCheckValue)
{
  // CRC-15/CAN check value for ASCII "123456789" is 0x059E (reveng CRC catalogue).
  const std::uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(can_crc15(text, 72), 0x059E);
}

TEST(FrameBits, UnstuffedLengthsMatchLinuxCanLength)
{
  // include/linux/can/length.h (2023): maximum frame lengths without bit stuffing, with IFS.
  EXPECT_EQ(frame_bits(frame(0x123, 8), Stuffing::none).total(), 111);
  EXPECT_EQ(frame_bits(frame(0x123, 8, true), Stuffing::none).total(), 131);
  EXPECT_EQ(frame_bits(frame(0x123, 64, false, true), Stuffing::none).total(), 579);
  EXPECT_EQ(frame_bits(frame(0x123, 64, true, true), Stuffing::none).total(), 598);
  // Classic: 47 + 8 n bits for a base frame.
  EXPECT_EQ(frame_bits(frame(0x080, 0), Stuffing::none).total(), 47);
}

TEST(FrameBits, WorstCaseNeverExceedsTheLinuxBound)
{
  // Worst cases over every id and payload in length.h: 135 (classic base, 8 bytes), 160
  // (classic extended), 712 (FD base, 64 bytes). Ours fixes the id, so it can only be lower.
  for (std::uint32_t id = 0; id < 0x800; id += 7) {
    EXPECT_LE(frame_bits(frame(id, 8), Stuffing::worst_case).total(), 135);
    EXPECT_LE(frame_bits(frame(id, 64, false, true), Stuffing::worst_case).total(), 712);
  }
  EXPECT_LE(frame_bits(frame(0x1ABCDEF, 8, true), Stuffing::worst_case).total(), 160);
}

TEST(FrameBits, AllZeroFrameHasAStuffBitEveryFiveBits)
{
  // id 0, DLC 0: SOF..DLC (19 bits) and the CRC (0, since the CRC of zeros is 0) are 34 zeros;
  // a stuff bit follows every 5th: 6 stuff bits, 47 + 6 = 53 bits.
  EXPECT_EQ(frame_bits(frame(0x000, 0), Stuffing::exact).total(), 53);
}

TEST(FrameBits, FdAllZeroHeaderCountsFixedStuffBits)
{
  // FD base id 0, DLC 0, BRS: SOF + 11 id + RRS + IDE = 14 zeros -> 2 stuff bits; FDF=1 res=0
  // BRS=1 ESI=0 DLC=0000: the run of 5 zeros ends the dynamic region, where the fixed stuff bit
  // replaces the dynamic one. Nominal: 17 + 2 + 13 (CRC delimiter..IFS) = 32 bits; data phase:
  // ESI + DLC (5) + stuff count (4) + CRC-17 + 6 fixed stuff bits = 32 bits.
  const FrameBits bits = frame_bits(frame(0x000, 0, false, true, true), Stuffing::exact);
  EXPECT_EQ(bits.nominal, 32);
  EXPECT_EQ(bits.data, 32);
}

TEST(FrameBits, ExactStuffingLiesBetweenNoneAndWorstCase)
{
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    const bool fd = (trial % 2) != 0;
    CanFrame f = frame(rng() & 0x7FFu, static_cast<std::uint8_t>(fd ? rng() % 65 : rng() % 9), false, fd, fd);
    for (std::uint8_t i = 0; i < f.length; ++i) {
      f.data[i] = static_cast<std::uint8_t>(rng());
    }
    const int none = frame_bits(f, Stuffing::none).total();
    const int exact = frame_bits(f, Stuffing::exact).total();
    const int worst = frame_bits(f, Stuffing::worst_case).total();
    ASSERT_LE(none, exact);
    ASSERT_LE(exact, worst) << "id " << f.id << " length " << int(f.length);
  }
}

TEST(FrameBits, WorstCaseCoversEveryAlternatingBytePayload)
{
  CanFrame f = frame(0x7E5, 8);
  const int worst = frame_bits(f, Stuffing::worst_case).total();
  int best_seen = 0;
  for (int pattern = 0; pattern < 256; ++pattern) {
    for (std::uint8_t i = 0; i < 8; ++i) {
      f.data[i] = static_cast<std::uint8_t>(i % 2 == 0 ? pattern : ~pattern);
    }
    best_seen = std::max(best_seen, frame_bits(f, Stuffing::exact).total());
  }
  EXPECT_LE(best_seen, worst);
  EXPECT_GT(best_seen, frame_bits(f, Stuffing::none).total());
}

// A raw DLC of 9..15 still carries 8 bytes, but its four bits are the ones on the wire.
TEST(FrameBits, AnEightByteFrameWithARawDlcAbove8StuffsItsDlcBits)
{
  CanFrame raw15 = frame(0x123, 8);
  raw15.len8_dlc = 15;
  EXPECT_EQ(frame_bits(raw15, Stuffing::none).total(), frame_bits(frame(0x123, 8), Stuffing::none).total());
  EXPECT_NE(frame_bits(raw15, Stuffing::exact).total(), frame_bits(frame(0x123, 8), Stuffing::exact).total());
}

TEST(FrameDuration, UsesTheDataBitrateForTheDataPhase)
{
  const FrameBits bits{32, 32};
  EXPECT_EQ(frame_duration_ns(bits, BusBitrate{1'000'000, 5'000'000}), 32'000 + 6'400);
  EXPECT_EQ(frame_duration_ns(FrameBits{53, 0}, BusBitrate{500'000, 0}), 106'000);
}

TEST(WireDataLength, RoundsFdLengthsUpToTheNextDlc)
{
  CanFrame f = frame(0x181, 10, false, true, true);
  EXPECT_EQ(wire_data_length(f), 12);
  f.length = 33;
  EXPECT_EQ(wire_data_length(f), 48);
  f.fd = false;
  f.length = 6;
  f.remote = true;
  EXPECT_EQ(wire_data_length(f), 0);
}

}  // namespace
}  // namespace pkc::hal::canopen
