// The candump -l line format: exact lines from can-utils' documented examples, round trips,
// and line-numbered errors for malformed input.

#include "hal/can/candump_log.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace pkc::hal {
namespace {

CanFrame classic(std::uint32_t id, std::vector<std::uint8_t> bytes, bool extended = false)
{
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.length = static_cast<std::uint8_t>(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    f.data[i] = bytes[i];
  }
  return f;
}

CandumpRecord parsed(const std::string& line)
{
  CandumpRecord record;
  const CandumpLineResult result = parse_candump_line(line, record);
  EXPECT_EQ(result.status, CandumpLineStatus::record) << line << ": " << result.message;
  return record;
}

std::string formatted(std::int64_t t_ns, const char* interface, const CanFrame& frame,
                      CanDirection direction = CanDirection::unspecified)
{
  std::string line;
  EXPECT_TRUE(format_candump_line(t_ns, interface, frame, direction, line));
  return line;
}

TEST(CandumpLog, ParsesTheCanUtilsExampleLine)
{
  const CandumpRecord r = parsed("(1436509052.249713) can0 123#DEADBEEF");
  EXPECT_EQ(r.timestamp_ns, 1436509052249713000);
  EXPECT_EQ(r.frame.timestamp_ns, r.timestamp_ns);
  EXPECT_EQ(r.interface, "can0");
  EXPECT_EQ(r.frame, classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_EQ(r.direction, CanDirection::unspecified);
}

TEST(CandumpLog, WritesTheCanUtilsExampleLine)
{
  EXPECT_EQ(formatted(1436509052249713000, "can0", classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF})),
            "(1436509052.249713) can0 123#DEADBEEF\n");
}

TEST(CandumpLog, WritesZeroPaddedSecondsAndTruncatesToMicroseconds)
{
  // candump prints "%010ld.%06ld"; sub-microsecond digits are dropped, not rounded.
  EXPECT_EQ(formatted(1'000'999, "vcan0", classic(0x7FF, {})), "(0000000000.001000) vcan0 7FF#\n");
}

// can-utils log2asc.c reads 6 fractional digits as microseconds and 9 as nanoseconds.
TEST(CandumpLog, ReadsSixFractionalDigitsAsMicrosecondsAndNineAsNanoseconds)
{
  EXPECT_EQ(parsed("(0.000001) can0 123#00").timestamp_ns, 1'000);
  EXPECT_EQ(parsed("(0.000000001) can0 123#00").timestamp_ns, 1);
  EXPECT_EQ(parsed("(1436509052.249713) can0 123#00").timestamp_ns, 1436509052249713000);
  EXPECT_EQ(parsed("(1436509052.249713123) can0 123#00").timestamp_ns, 1436509052249713123);
}

TEST(CandumpLog, EightDigitIdsAreExtended)
{
  const CandumpRecord r = parsed("(0.000000) can0 12345678#0011");
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x12345678U);
  EXPECT_EQ(formatted(0, "can0", classic(0x5, {0x11}, true)), "(0000000000.000000) can0 00000005#11\n");
}

TEST(CandumpLog, RemoteFramesCarryTheirOptionalDlc)
{
  const CandumpRecord plain = parsed("(1.000000) can0 321#R");
  EXPECT_TRUE(plain.frame.remote);
  EXPECT_EQ(plain.frame.length, 0);
  const CandumpRecord with_dlc = parsed("(1.000000) can0 701#r5");
  EXPECT_TRUE(with_dlc.frame.remote);
  EXPECT_EQ(with_dlc.frame.length, 5);
  EXPECT_EQ(formatted(1'000'000'000, "can0", with_dlc.frame), "(0000000001.000000) can0 701#R5\n");
  EXPECT_EQ(formatted(1'000'000'000, "can0", plain.frame), "(0000000001.000000) can0 321#R\n");
}

TEST(CandumpLog, FdFramesCarryFlagsNibbleAndUpTo64Bytes)
{
  std::string line = "(2.500000) can1 123##3";
  for (int i = 0; i < 64; ++i) {
    line += "A5";
  }
  const CandumpRecord r = parsed(line);
  EXPECT_TRUE(r.frame.fd);
  EXPECT_TRUE(r.frame.bitrate_switch);
  EXPECT_TRUE(r.frame.error_state_indicator);
  EXPECT_EQ(r.frame.length, 64);
  EXPECT_EQ(r.frame.data[63], 0xA5);
  EXPECT_EQ(r.timestamp_ns, 2'500'000'000);

  CanFrame f = classic(0x10, {0x01, 0x02});
  f.fd = true;
  f.bitrate_switch = true;
  EXPECT_EQ(formatted(0, "can1", f), "(0000000000.000000) can1 010##10102\n");
}

TEST(CandumpLog, ErrorFramesHaveTheErrorFlagInTheirId)
{
  const CandumpRecord r = parsed("(1.000000) can0 20000040#0000000000000000");
  EXPECT_TRUE(r.frame.error);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x40U);  // CAN_ERR_BUSOFF
  EXPECT_EQ(r.frame.length, 8);
  EXPECT_EQ(formatted(1'000'000'000, "can0", r.frame), "(0000000001.000000) can0 20000040#0000000000000000\n");
}

TEST(CandumpLog, DirectionSuffixIsReadAndWritten)
{
  EXPECT_EQ(parsed("(1.000000) can0 123#00 R").direction, CanDirection::rx);
  EXPECT_EQ(parsed("(1.000000) can0 123#00 t").direction, CanDirection::tx);
  EXPECT_EQ(formatted(0, "can0", classic(0x1, {}), CanDirection::tx), "(0000000000.000000) can0 001# T\n");
  EXPECT_EQ(formatted(0, "can0", classic(0x1, {}), CanDirection::rx), "(0000000000.000000) can0 001# R\n");
}

TEST(CandumpLog, AcceptsDotSeparatorsLowercaseHexCrlfAndPaddedNames)
{
  // candump pads the interface column ("%*s") when logging several interfaces.
  const CandumpRecord r = parsed("(1.000001)   can0 1ab#de.ad.be.ef\r\n");
  EXPECT_EQ(r.frame, classic(0x1AB, {0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_EQ(r.timestamp_ns, 1'000'001'000);
}

TEST(CandumpLog, RoundTripsRandomFramesExactly)
{
  std::mt19937 rng(7);
  constexpr std::array<std::uint8_t, 16> kFdLengths{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (int n = 0; n < 2000; ++n) {
    CanFrame f;
    const unsigned kind = rng() % 4;
    f.extended = (rng() % 2) == 0U;
    f.id = rng() & (f.extended ? CanFrame::kExtendedIdMask : CanFrame::kStandardIdMask);
    if (kind == 0) {
      f.remote = true;
      f.length = static_cast<std::uint8_t>(rng() % 9);
    } else if (kind == 1) {
      f.fd = true;
      f.bitrate_switch = (rng() % 2) == 0U;
      f.error_state_indicator = (rng() % 2) == 0U;
      f.length = kFdLengths[rng() % kFdLengths.size()];
    } else if (kind == 2) {
      f.extended = false;
      f.error = true;
      f.id = rng() & 0x3FFU;
      f.length = 8;
    } else {
      f.length = static_cast<std::uint8_t>(rng() % 9);
    }
    if (!f.remote) {
      for (std::uint8_t i = 0; i < f.length; ++i) {
        f.data[i] = static_cast<std::uint8_t>(rng());
      }
    }
    const std::int64_t t_us = static_cast<std::int64_t>(rng()) * 1000 + (rng() % 1000);
    const CandumpRecord r = parsed(formatted(t_us * 1000, "can0", f, CanDirection::tx));
    EXPECT_EQ(r.frame, f) << "frame " << n;
    EXPECT_EQ(r.timestamp_ns, t_us * 1000);
    EXPECT_EQ(r.direction, CanDirection::tx);
  }
}

TEST(CandumpLog, RefusesToWriteWhatNoReaderCouldParse)
{
  std::string line = "x";
  EXPECT_FALSE(format_candump_line(-1, "can0", classic(1, {}), CanDirection::rx, line));
  EXPECT_TRUE(line.empty());
  EXPECT_FALSE(format_candump_line(0, "", classic(1, {}), CanDirection::rx, line));
  EXPECT_FALSE(format_candump_line(0, "can 0", classic(1, {}), CanDirection::rx, line));
  EXPECT_FALSE(format_candump_line(0, "a_sixteen_chars_", classic(1, {}), CanDirection::rx, line));
  EXPECT_FALSE(format_candump_line(0, "can0", classic(0x800, {}), CanDirection::rx, line));
  CanFrame fd10 = classic(1, {1, 2, 3, 4, 5, 6, 7, 8});
  fd10.fd = true;
  fd10.length = 10;
  EXPECT_FALSE(format_candump_line(0, "can0", fd10, CanDirection::rx, line));
}

TEST(CandumpLog, BlankLinesAreSkipped)
{
  CandumpRecord r;
  EXPECT_EQ(parse_candump_line("", r).status, CandumpLineStatus::blank);
  EXPECT_EQ(parse_candump_line(" \t \r\n", r).status, CandumpLineStatus::blank);
}

struct MalformedCase {
  const char* name;
  const char* line;
  const char* message_part;
};

class CandumpMalformedLine : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(CandumpMalformedLine, IsRejectedWithAReason)
{
  CandumpRecord r;
  const CandumpLineResult result = parse_candump_line(GetParam().line, r);
  EXPECT_EQ(result.status, CandumpLineStatus::malformed) << GetParam().line;
  EXPECT_NE(result.message.find(GetParam().message_part), std::string::npos) << result.message;
}

INSTANTIATE_TEST_SUITE_P(
    CandumpLog, CandumpMalformedLine,
    ::testing::Values(MalformedCase{"MissingFrame", "(1.000000) can0", "expected"},
                      MalformedCase{"TimestampWithoutParentheses", "1.000000 can0 123#00", "timestamp"},
                      MalformedCase{"TimestampWithoutFraction", "(1) can0 123#00", "timestamp"},
                      MalformedCase{"TimestampWithEmptyFraction", "(1.) can0 123#00", "timestamp"},
                      MalformedCase{"NonDigitSeconds", "(x.500000) can0 123#00", "non-digit"},
                      MalformedCase{"NonDigitFraction", "(1.00000x) can0 123#00", "non-digit in its fraction"},
                      // A decimal to the float-minded, a count of microseconds to canplayer.
                      MalformedCase{"OneFractionDigit", "(1.5) can0 123#00", "has 1 fractional digit;"},
                      MalformedCase{"FiveFractionDigits", "(1.50000) can0 123#00", "has 5 fractional digits"},
                      MalformedCase{"SevenFractionDigits", "(1.5000000) can0 123#00", "has 7 fractional digits"},
                      MalformedCase{"TenFractionDigits", "(1.0000000001) can0 123#00", "has 10 fractional digits"},
                      MalformedCase{"SecondsOutOfRange", "(99999999999999999999.000000) can0 123#00", "out of range"},
                      MalformedCase{"TwoDigitId", "(1.000000) can0 12#00", "3- or 8-digit"},
                      MalformedCase{"NoHashAfterId", "(1.000000) can0 123400", "3- or 8-digit"},
                      MalformedCase{"NonHexId", "(1.000000) can0 12G#00", "invalid hex digit in id"},
                      MalformedCase{"StandardIdAbove11Bits", "(1.000000) can0 800#00", "exceeds 11 bits"},
                      MalformedCase{"FlagBitsAbove29BitId", "(1.000000) can0 40000000#00", "above the 29-bit id"},
                      MalformedCase{"OddDataDigits", "(1.000000) can0 123#0", "odd number"},
                      MalformedCase{"NonHexData", "(1.000000) can0 123#0X", "invalid hex digit in data"},
                      MalformedCase{"NineClassicBytes", "(1.000000) can0 123#001122334455667788", "more than 8"},
                      MalformedCase{"RemoteDlcAbove8", "(1.000000) can0 123#R9", "remote frame"},
                      MalformedCase{"RemoteWithTrailingText", "(1.000000) can0 123#RR", "remote frame"},
                      MalformedCase{"RawDlcAfterFewerThan8Bytes", "(1.000000) can0 123#1122_9", "raw DLC"},
                      MalformedCase{"RawDlcWithTwoDigits", "(1.000000) can0 123#1122334455667788_9A", "raw DLC"},
                      MalformedCase{"RawDlcOnAnFdFrame", "(1.000000) can0 123##01122334455667788_9", "invalid hex"},
                      MalformedCase{"FdWithoutFlags", "(1.000000) can0 123##", "flags nibble"},
                      MalformedCase{"FdWithInvalidLength", "(1.000000) can0 123##1000102030405060708090A", "not 11"},
                      MalformedCase{"RemoteErrorFrame", "(1.000000) can0 20000004#R", "error frame cannot be a remote"},
                      MalformedCase{"FdErrorFrame", "(1.000000) can0 20000004##1", "error frame cannot be a CAN FD"},
                      MalformedCase{"UnknownDirection", "(1.000000) can0 123#00 X", "direction"},
                      MalformedCase{"TextAfterDirection", "(1.000000) can0 123#00 R extra", "unexpected text"},
                      MalformedCase{"InterfaceNameTooLong", "(1.000000) a_sixteen_chars_ 123#00", "interface name"}),
    [](const ::testing::TestParamInfo<MalformedCase>& param_info) { return std::string(param_info.param.name); });

TEST(CandumpReader, ReportsTheLineNumberOfTheFirstMalformedLine)
{
  std::istringstream in("(1.000000) can0 123#00\n\n(2.000000) can0 123#0\n(3.000000) can0 123#00\n");
  std::vector<CandumpRecord> records;
  const CandumpReadResult result = read_candump_log(in, records);
  EXPECT_EQ(result.status, CandumpReadStatus::malformed);
  EXPECT_EQ(result.line, 3U);
  EXPECT_EQ(result.message.rfind("line 3: ", 0), 0U) << result.message;
  EXPECT_EQ(records.size(), 1U);
}

TEST(CandumpReader, ContinuesAfterAMalformedLineWhenAskedForMore)
{
  std::istringstream in("garbage\n(3.000000) can0 123#00");  // last line without '\n', as asc2log writes
  CandumpReader reader(in);
  CandumpRecord record;
  EXPECT_EQ(reader.next(record).status, CandumpReadStatus::malformed);
  const CandumpReadResult second = reader.next(record);
  EXPECT_EQ(second.status, CandumpReadStatus::record);
  EXPECT_EQ(second.line, 2U);
  EXPECT_EQ(record.timestamp_ns, 3'000'000'000);
  EXPECT_EQ(reader.next(record).status, CandumpReadStatus::end_of_log);
}

// canplayer.c reads only lines whose first character is '(' and skips the rest, even a frame line
// indented by a space; a reader asked to do the same still refuses a malformed frame line and
// still counts DROPCOUNT notices.
TEST(CandumpReader, SkipsOtherLinesAsCommentsOnlyWhenAsked)
{
  const std::string log = "# recorded on the robot\n"
                          "(1.000000) can0 123#00\n"
                          "DROPCOUNT: dropped 2 CAN frames on 'can0' socket (total drops 2)\n"
                          "1.000000 can0 123#00\n"
                          " (1.500000) can0 125#02\n"
                          "(2.000000) can0 124#01\n";
  std::istringstream strict_in(log);
  std::vector<CandumpRecord> strict;
  EXPECT_EQ(read_candump_log(strict_in, strict).status, CandumpReadStatus::malformed);
  EXPECT_TRUE(strict.empty());
  std::istringstream in(log);
  std::vector<CandumpRecord> records;
  const CandumpReadResult result = read_candump_log(in, records, CandumpOtherLines::skipped);
  EXPECT_EQ(result.status, CandumpReadStatus::end_of_log) << result.message;
  EXPECT_EQ(result.dropped_frames, 2U);
  ASSERT_EQ(records.size(), 2U);
  EXPECT_EQ(records[1].frame.id, 0x124U);
  std::istringstream bad("# comment\n(1.000000) can0 123#0\n");
  const CandumpReadResult malformed = read_candump_log(bad, records, CandumpOtherLines::skipped);
  EXPECT_EQ(malformed.status, CandumpReadStatus::malformed);
  EXPECT_EQ(malformed.line, 2U);
}

// can-utils lib.c: an 8-byte classic frame sent with DLC 9..15 (CAN_CTRLMODE_CC_LEN8_DLC) is
// written "<data>_<raw dlc>", a remote one "R8_<raw dlc>"; a digit of 8 or less carries nothing.
TEST(CandumpLog, KeepsTheRawDlcOfAnEightByteClassicFrame)
{
  const CandumpRecord data = parsed("(1436509052.249713) can0 123#1122334455667788_9");
  EXPECT_EQ(data.frame.length, 8);
  EXPECT_EQ(data.frame.len8_dlc, 9);
  EXPECT_EQ(data.frame.data[7], 0x88);
  EXPECT_EQ(formatted(data.timestamp_ns, "can0", data.frame), "(1436509052.249713) can0 123#1122334455667788_9\n");
  const CandumpRecord remote = parsed("(1436509052.249713) can0 123#R8_F");
  EXPECT_TRUE(remote.frame.remote);
  EXPECT_EQ(remote.frame.length, 8);
  EXPECT_EQ(remote.frame.len8_dlc, 15);
  EXPECT_EQ(formatted(remote.timestamp_ns, "can0", remote.frame), "(1436509052.249713) can0 123#R8_F\n");
  EXPECT_EQ(parsed("(1.000000) can0 123#1122334455667788_5").frame.len8_dlc, 0);
  CanFrame without = data.frame;
  without.len8_dlc = 0;
  EXPECT_FALSE(without == data.frame);
}

// can-utils candump.c writes this notice into its -l log when a socket lost frames; canplayer skips
// it. A capture with one must read to its end, and say how many frames it lost.
TEST(CandumpLog, ReadsCandumpsDropCountNoticeAsNoFrame)
{
  CandumpRecord record;
  const CandumpLineResult plural =
      parse_candump_line("DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)\n", record);
  EXPECT_EQ(plural.status, CandumpLineStatus::drop_count);
  EXPECT_EQ(plural.dropped_frames, 3U);
  const CandumpLineResult singular =
      parse_candump_line("DROPCOUNT: dropped 1 CAN frame on 'can1' socket (total drops 4)", record);
  EXPECT_EQ(singular.status, CandumpLineStatus::drop_count);
  EXPECT_EQ(singular.dropped_frames, 1U);
  EXPECT_EQ(parse_candump_line("DROPCOUNT: dropped many CAN frames", record).status, CandumpLineStatus::malformed);
  EXPECT_EQ(parse_candump_line("DROPCOUNT: dropped 3 frames", record).status, CandumpLineStatus::malformed);
}

TEST(CandumpReader, SkipsAndCountsDropCountNoticesBetweenFrames)
{
  std::istringstream in("(1.000000) can0 123#00\n"
                        "DROPCOUNT: dropped 2 CAN frames on 'can0' socket (total drops 2)\n"
                        "(2.000000) can0 124#01\n"
                        "DROPCOUNT: dropped 1 CAN frame on 'can0' socket (total drops 3)\n");
  std::vector<CandumpRecord> records;
  const CandumpReadResult result = read_candump_log(in, records);
  EXPECT_EQ(result.status, CandumpReadStatus::end_of_log) << result.message;
  EXPECT_EQ(result.dropped_frames, 3U);
  ASSERT_EQ(records.size(), 2U);
  EXPECT_EQ(records[1].frame.id, 0x124U);
}

TEST(CandumpWriter, WritesOneLinePerRecordAndRefusesInvalidOnes)
{
  std::ostringstream out;
  CandumpWriter writer(out);
  EXPECT_EQ(writer.write(1'000'000'000, "can0", classic(0x181, {0x37}), CanDirection::rx), CandumpWriteStatus::ok);
  EXPECT_EQ(writer.write(0, "can0", classic(0x900, {})), CandumpWriteStatus::invalid_record);
  EXPECT_EQ(out.str(), "(0000000001.000000) can0 181#37 R\n");
}

}  // namespace
}  // namespace pkc::hal
