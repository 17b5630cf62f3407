#pragma once
// The can-utils `candump -l` log format, one frame per line:
//   (1436509052.249713) can0 123#DEADBEEF        classic, standard id (3 hex digits)
//   (1436509052.249713) can0 12345678#0011 T     extended id (8 hex digits), direction suffix
//   (1436509052.249713) can0 321#R3              remote frame, optional DLC
//   (1436509052.249713) can0 123#1122334455667788_9   8 bytes sent with the raw DLC 9..F (len8_dlc)
//   (1436509052.249713) can0 123##1DEADBEEF      CAN FD: '##', flags nibble (1 = BRS, 2 = ESI), data
//   (1436509052.249713) can0 20000040#0000000000000000   error frame (CAN_ERR_FLAG set in the id)
// Frame syntax from can-utils lib.c (sprint_canframe / parse_canframe); the optional " R"/" T"
// direction suffix is the one newer can-utils tools and python-can's CanutilsLogWriter write.
// candump -l also writes, when a socket lost frames (SO_RXQ_OVFL),
//   DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)
// which the reader skips and counts, as canplayer skips it.

#include "hal/can/can_frame.hpp"

#include <cstddef>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace pkc::hal {

enum class CanDirection : std::uint8_t { unspecified, rx, tx };

struct CandumpRecord {
  std::int64_t timestamp_ns = 0;  // log time; the line holds us (6 fractional digits), the reader also accepts ns (9)
  std::string interface;          // e.g. "can0"
  CanFrame frame;                 // frame.timestamp_ns == timestamp_ns after parsing
  CanDirection direction = CanDirection::unspecified;
};

// Longest line the writer produces: "(" 20-digit seconds "." 6 ")" " " 15-char name " " 8-digit id
// "##" flag, 128 hex digits, " T", newline; rounded up.
inline constexpr std::size_t kCandumpMaxLineLength = 200;
inline constexpr std::size_t kCandumpMaxInterfaceLength = 15;  // IFNAMSIZ - 1 (linux/if.h)

enum class CandumpLineStatus : std::uint8_t {
  record,     // the line held a frame
  blank,      // empty or whitespace only: skipped
  drop_count, // candump's DROPCOUNT notice: no frame; dropped_frames says how many were lost
  malformed,  // see the message
};

struct CandumpLineResult {
  CandumpLineStatus status = CandumpLineStatus::blank;
  std::string message;  // why a line is malformed, e.g. "data has an odd number of hex digits"
  std::uint64_t dropped_frames = 0;  // drop_count: the frames the capture lost at this point
};

// Parses one line (without or with its '\n'); never reads past line.
CandumpLineResult parse_candump_line(std::string_view line, CandumpRecord& record);

// Writes one line, '\n' terminated, into out (cleared first). False (and out empty) when the
// record cannot be written: negative time, invalid frame, empty or over-long or spaced name.
bool format_candump_line(std::int64_t timestamp_ns, std::string_view interface, const CanFrame& frame,
                         CanDirection direction, std::string& out);

enum class CandumpReadStatus : std::uint8_t { record, end_of_log, malformed, stream_error };

struct CandumpReadResult {
  CandumpReadStatus status = CandumpReadStatus::end_of_log;
  std::size_t line = 0;  // 1-based number of the line the record or the error is on
  std::string message;   // "line 7: data has an odd number of hex digits"
  std::uint64_t dropped_frames = 0;  // sum of the DROPCOUNT notices read so far
};

// A line that does not start with '(' and is no DROPCOUNT notice: parsed like any other (so a
// frame line that lost its timestamp is malformed), or skipped unread, as can-utils' canplayer
// skips every line whose first character is not '('.
enum class CandumpOtherLines : std::uint8_t { parsed, skipped };

// Reads records one at a time, skipping blank lines and counting DROPCOUNT notices.
class CandumpReader {
public:
  explicit CandumpReader(std::istream& in, CandumpOtherLines other_lines = CandumpOtherLines::parsed)
      : in_(in), other_lines_(other_lines)
  {
  }
  CandumpReadResult next(CandumpRecord& record);

private:
  std::istream& in_;
  CandumpOtherLines other_lines_;
  std::string line_;
  std::size_t line_number_ = 0;
  std::uint64_t dropped_frames_ = 0;
};

// Reads a whole log; stops at the first malformed line (records before it are kept).
CandumpReadResult read_candump_log(std::istream& in, std::vector<CandumpRecord>& records,
                                   CandumpOtherLines other_lines = CandumpOtherLines::parsed);

enum class CandumpWriteStatus : std::uint8_t { ok, invalid_record, stream_error };

class CandumpWriter {
public:
  explicit CandumpWriter(std::ostream& out) : out_(out) { line_.reserve(kCandumpMaxLineLength); }
  CandumpWriteStatus write(std::int64_t timestamp_ns, std::string_view interface, const CanFrame& frame,
                           CanDirection direction = CanDirection::unspecified);
  CandumpWriteStatus write(const CandumpRecord& record)
  {
    return write(record.timestamp_ns, record.interface, record.frame, record.direction);
  }

private:
  std::ostream& out_;
  std::string line_;
};

}  // namespace pkc::hal
