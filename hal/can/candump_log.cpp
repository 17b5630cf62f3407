#include "hal/can/candump_log.hpp"

#include "hal/can/can_error_frame.hpp"

#include <array>
#include <cinttypes>
#include <cstdio>
#include <limits>
#include <utility>

namespace pkc::hal {
namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;
constexpr std::int64_t kMaxSeconds = std::numeric_limits<std::int64_t>::max() / kNsPerSecond - 1;
constexpr std::size_t kStandardIdDigits = 3;  // "%03X" in sprint_canframe
constexpr std::size_t kExtendedIdDigits = 8;  // "%08X" in sprint_canframe
constexpr std::uint8_t kFdFlagBrs = 0x01U;    // CANFD_BRS (linux/can.h)
constexpr std::uint8_t kFdFlagEsi = 0x02U;    // CANFD_ESI (linux/can.h)
constexpr std::array<char, 16> kHexDigits{'0', '1', '2', '3', '4', '5', '6', '7',
                                          '8', '9', 'A', 'B', 'C', 'D', 'E', 'F'};

int hex_value(char c)
{
  if (c >= '0' && c <= '9') {
    return c - '0';
  }
  if (c >= 'A' && c <= 'F') {
    return c - 'A' + 10;
  }
  if (c >= 'a' && c <= 'f') {
    return c - 'a' + 10;
  }
  return -1;
}

bool is_field_separator(char c) { return c == ' ' || c == '\t'; }

bool is_valid_interface(std::string_view name)
{
  if (name.empty() || name.size() > kCandumpMaxInterfaceLength) {
    return false;
  }
  for (const char c : name) {
    if (c <= ' ' || c > '~') {
      return false;
    }
  }
  return true;
}

// Shows an offending field in a message without letting control bytes or megabytes through.
std::string quoted(std::string_view text)
{
  constexpr std::size_t kShown = 32;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < kShown; ++i) {
    const char c = text[i];
    out += (c >= ' ' && c <= '~') ? c : '?';
  }
  if (text.size() > kShown) {
    out += "...";
  }
  out += "'";
  return out;
}

CandumpLineResult malformed(std::string message)
{
  return {CandumpLineStatus::malformed, std::move(message)};
}

CandumpLineResult parse_timestamp(std::string_view field, std::int64_t& timestamp_ns)
{
  if (field.size() < 5 || field.front() != '(' || field.back() != ')') {
    return malformed("timestamp " + quoted(field) + " is not '(<seconds>.<fraction>)'");
  }
  const std::string_view inner = field.substr(1, field.size() - 2);
  const std::size_t dot = inner.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == inner.size()) {
    return malformed("timestamp " + quoted(field) + " is not '(<seconds>.<fraction>)'");
  }
  std::int64_t seconds = 0;
  for (std::size_t i = 0; i < dot; ++i) {
    const char c = inner[i];
    if (c < '0' || c > '9') {
      return malformed("timestamp " + quoted(field) + " has a non-digit in its seconds");
    }
    seconds = seconds * 10 + (c - '0');
    if (seconds > kMaxSeconds) {
      return malformed("timestamp " + quoted(field) + " is out of range");
    }
  }
  const std::string_view fraction = inner.substr(dot + 1);
  for (const char c : fraction) {
    if (c < '0' || c > '9') {
      return malformed("timestamp " + quoted(field) + " has a non-digit in its fraction");
    }
  }
  // can-utils log2asc.c: 6 or 9 decimal places only, as canplayer reads the fraction as a count, not a decimal.
  if (fraction.size() != 6 && fraction.size() != 9) {
    return malformed("timestamp " + quoted(field) + " has " + std::to_string(fraction.size()) + " fractional digit" +
                     (fraction.size() == 1 ? "" : "s") + "; candump logs have 6 (microseconds) or 9 (nanoseconds)");
  }
  std::int64_t fraction_ns = 0;
  for (const char c : fraction) {
    fraction_ns = fraction_ns * 10 + (c - '0');
  }
  if (fraction.size() == 6) {
    fraction_ns *= 1000;
  }
  timestamp_ns = seconds * kNsPerSecond + fraction_ns;
  return {CandumpLineStatus::record, {}};
}

// can-utils lib.c writes an 8-byte classic frame's raw DLC 9..15 after '_' (CC_DLC_DELIM) and,
// parsing, keeps only a digit 9..F.
constexpr char kRawDlcDelimiter = '_';

std::uint8_t raw_dlc(char digit)
{
  const int v = hex_value(digit);
  return v > CanFrame::kClassicMaxLength ? static_cast<std::uint8_t>(v) : std::uint8_t{0};
}

// Hex bytes with optional '.' separators, as parse_canframe accepts them.
CandumpLineResult parse_data(std::string_view text, std::uint8_t max_length, CanFrame& frame)
{
  std::size_t i = 0;
  std::uint8_t n = 0;
  while (true) {
    if (i < text.size() && text[i] == '.') {
      ++i;
    }
    if (i >= text.size()) {
      break;
    }
    if (n == max_length) {
      return malformed("more than " + std::to_string(max_length) + " data bytes");
    }
    if (i + 1 >= text.size()) {
      return malformed("data has an odd number of hex digits");
    }
    const int high = hex_value(text[i]);
    const int low = hex_value(text[i + 1]);
    if (high < 0 || low < 0) {
      return malformed("invalid hex digit in data " + quoted(text));
    }
    frame.data[n++] = static_cast<std::uint8_t>((high << 4) | low);
    i += 2;
  }
  frame.length = n;
  return {CandumpLineStatus::record, {}};
}

CandumpLineResult parse_frame(std::string_view field, CanFrame& frame)
{
  frame = CanFrame{};
  const std::size_t hash = field.find('#');
  if (hash != kStandardIdDigits && hash != kExtendedIdDigits) {
    return malformed("frame " + quoted(field) + " does not start with a 3- or 8-digit hex id and '#'");
  }
  std::uint32_t raw_id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(field[i]);
    if (v < 0) {
      return malformed("invalid hex digit in id " + quoted(field.substr(0, hash)));
    }
    raw_id = (raw_id << 4) | static_cast<std::uint32_t>(v);
  }
  if (hash == kStandardIdDigits) {
    if (raw_id > CanFrame::kStandardIdMask) {
      return malformed("standard id " + quoted(field.substr(0, hash)) + " exceeds 11 bits");
    }
  } else if ((raw_id & can_error::kFlag) != 0U) {
    frame.error = true;
    raw_id &= ~can_error::kFlag;
  } else {
    frame.extended = true;
  }
  if (raw_id > CanFrame::kExtendedIdMask) {
    return malformed("id " + quoted(field.substr(0, hash)) + " has bits set above the 29-bit id");
  }
  frame.id = raw_id;

  const std::string_view rest = field.substr(hash + 1);
  if (!rest.empty() && (rest.front() == 'R' || rest.front() == 'r')) {
    if (frame.error) {
      return malformed("an error frame cannot be a remote frame");
    }
    frame.remote = true;
    if (rest.size() == 1) {
      return {CandumpLineStatus::record, {}};
    }
    if (rest.size() == 2 && rest[1] >= '0' && rest[1] <= '8') {
      frame.length = static_cast<std::uint8_t>(rest[1] - '0');
      return {CandumpLineStatus::record, {}};
    }
    if (rest.size() == 4 && rest[1] == '8' && rest[2] == kRawDlcDelimiter && hex_value(rest[3]) >= 0) {
      frame.length = CanFrame::kClassicMaxLength;
      frame.len8_dlc = raw_dlc(rest[3]);
      return {CandumpLineStatus::record, {}};
    }
    return malformed("remote frame " + quoted(field) + " must end in 'R', 'R<dlc 0..8>' or 'R8_<raw dlc>'");
  }
  if (!rest.empty() && rest.front() == '#') {
    if (frame.error) {
      return malformed("an error frame cannot be a CAN FD frame");
    }
    if (rest.size() < 2 || hex_value(rest[1]) < 0) {
      return malformed("CAN FD frame " + quoted(field) + " lacks its flags nibble after '##'");
    }
    const auto flags = static_cast<std::uint8_t>(hex_value(rest[1]));
    frame.fd = true;
    frame.bitrate_switch = (flags & kFdFlagBrs) != 0U;
    frame.error_state_indicator = (flags & kFdFlagEsi) != 0U;
    CandumpLineResult data = parse_data(rest.substr(2), CanFrame::kFdMaxLength, frame);
    if (data.status == CandumpLineStatus::record && !is_fd_length(frame.length)) {
      return malformed("CAN FD frames carry 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes, not " +
                       std::to_string(frame.length));
    }
    return data;
  }
  const std::size_t delimiter = rest.find(kRawDlcDelimiter);
  CandumpLineResult data = parse_data(rest.substr(0, delimiter), CanFrame::kClassicMaxLength, frame);
  if (data.status != CandumpLineStatus::record || delimiter == std::string_view::npos) {
    return data;
  }
  if (frame.length != CanFrame::kClassicMaxLength || frame.error || delimiter + 2 != rest.size() ||
      hex_value(rest[delimiter + 1]) < 0) {
    return malformed("a raw DLC '_<hex digit>' follows 8 data bytes of a classic frame only, got " + quoted(field));
  }
  frame.len8_dlc = raw_dlc(rest[delimiter + 1]);
  return data;
}

void append_hex(std::string& out, std::uint32_t value, int digits)
{
  for (int shift = (digits - 1) * 4; shift >= 0; shift -= 4) {
    out += kHexDigits[(value >> static_cast<unsigned>(shift)) & 0xFU];
  }
}

// "DROPCOUNT: dropped <n> CAN frame[s] on '<interface>' socket (total drops <m>)", as can-utils
// candump.c writes it into its log; false for any other line.
bool parse_drop_count(std::string_view line, std::uint64_t& dropped)
{
  constexpr std::string_view kPrefix = "DROPCOUNT: dropped ";
  constexpr std::string_view kUnit = " CAN frame";
  if (line.substr(0, kPrefix.size()) != kPrefix) {
    return false;
  }
  std::size_t i = kPrefix.size();
  dropped = 0;
  const std::size_t digits_from = i;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9' && i - digits_from < 10) {
    dropped = dropped * 10 + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
  }
  return i > digits_from && line.substr(i, kUnit.size()) == kUnit;
}

}  // namespace

CandumpLineResult parse_candump_line(std::string_view line, CandumpRecord& record)
{
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) {
    line.remove_suffix(1);
  }
  std::uint64_t dropped = 0;
  if (parse_drop_count(line, dropped)) {
    return {CandumpLineStatus::drop_count, {}, dropped};
  }
  constexpr std::size_t kMaxFields = 4;
  std::array<std::string_view, kMaxFields> fields{};
  std::size_t count = 0;
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && is_field_separator(line[i])) {
      ++i;
    }
    if (i >= line.size()) {
      break;
    }
    const std::size_t start = i;
    while (i < line.size() && !is_field_separator(line[i])) {
      ++i;
    }
    if (count == kMaxFields) {
      return malformed("unexpected text after the direction: " + quoted(line.substr(start)));
    }
    fields[count++] = line.substr(start, i - start);
  }
  if (count == 0) {
    return {CandumpLineStatus::blank, {}};
  }
  if (count < 3) {
    return malformed("expected '(<seconds>.<fraction>) <interface> <frame>', got " + quoted(line));
  }
  CandumpLineResult result = parse_timestamp(fields[0], record.timestamp_ns);
  if (result.status != CandumpLineStatus::record) {
    return result;
  }
  if (!is_valid_interface(fields[1])) {
    return malformed("interface name " + quoted(fields[1]) + " is not 1 to 15 printable characters");
  }
  record.interface.assign(fields[1]);
  result = parse_frame(fields[2], record.frame);
  if (result.status != CandumpLineStatus::record) {
    return result;
  }
  record.frame.timestamp_ns = record.timestamp_ns;
  record.direction = CanDirection::unspecified;
  if (count == kMaxFields) {
    const std::string_view d = fields[3];
    if (d == "R" || d == "r") {
      record.direction = CanDirection::rx;
    } else if (d == "T" || d == "t") {
      record.direction = CanDirection::tx;
    } else {
      return malformed("direction " + quoted(d) + " is neither 'R' nor 'T'");
    }
  }
  return result;
}

bool format_candump_line(std::int64_t timestamp_ns, std::string_view interface, const CanFrame& frame,
                         CanDirection direction, std::string& out)
{
  out.clear();
  if (timestamp_ns < 0 || !is_valid_interface(interface) || !is_valid(frame)) {
    return false;
  }
  // candump: "(%010ld.%06ld) %s %s"; the log keeps microseconds.
  std::array<char, 40> stamp{};
  std::snprintf(stamp.data(), stamp.size(), "(%010" PRId64 ".%06" PRId64 ") ", timestamp_ns / kNsPerSecond,
                (timestamp_ns % kNsPerSecond) / 1000);
  out += stamp.data();
  out += interface;
  out += ' ';
  if (frame.error) {
    append_hex(out, frame.id | can_error::kFlag, static_cast<int>(kExtendedIdDigits));
  } else if (frame.extended) {
    append_hex(out, frame.id, static_cast<int>(kExtendedIdDigits));
  } else {
    append_hex(out, frame.id, static_cast<int>(kStandardIdDigits));
  }
  out += '#';
  if (frame.remote) {
    out += 'R';
    if (frame.length != 0) {
      out += static_cast<char>('0' + frame.length);
    }
  } else {
    if (frame.fd) {
      const auto flags = static_cast<std::uint32_t>((frame.bitrate_switch ? kFdFlagBrs : 0U) |
                                                    (frame.error_state_indicator ? kFdFlagEsi : 0U));
      out += '#';
      append_hex(out, flags, 1);
    }
    for (std::uint8_t i = 0; i < frame.length; ++i) {
      append_hex(out, frame.data[i], 2);
    }
  }
  if (frame.len8_dlc != 0) {  // after "R8" or the 8 data bytes; is_valid rules it out elsewhere
    out += kRawDlcDelimiter;
    append_hex(out, frame.len8_dlc, 1);
  }
  if (direction == CanDirection::rx) {
    out += " R";
  } else if (direction == CanDirection::tx) {
    out += " T";
  }
  out += '\n';
  return true;
}

CandumpReadResult CandumpReader::next(CandumpRecord& record)
{
  while (std::getline(in_, line_)) {
    ++line_number_;
    CandumpLineResult parsed = parse_candump_line(line_, record);
    if (parsed.status == CandumpLineStatus::drop_count) {
      dropped_frames_ += parsed.dropped_frames;
      continue;
    }
    if (other_lines_ == CandumpOtherLines::skipped && !line_.starts_with('(')) {
      continue;
    }
    if (parsed.status == CandumpLineStatus::record) {
      return {CandumpReadStatus::record, line_number_, {}, dropped_frames_};
    }
    if (parsed.status == CandumpLineStatus::malformed) {
      return {CandumpReadStatus::malformed, line_number_,
              "line " + std::to_string(line_number_) + ": " + parsed.message, dropped_frames_};
    }
  }
  if (in_.bad()) {
    return {CandumpReadStatus::stream_error, line_number_,
            "line " + std::to_string(line_number_ + 1) + ": the stream failed while reading", dropped_frames_};
  }
  return {CandumpReadStatus::end_of_log, line_number_, {}, dropped_frames_};
}

CandumpReadResult read_candump_log(std::istream& in, std::vector<CandumpRecord>& records,
                                   CandumpOtherLines other_lines)
{
  CandumpReader reader(in, other_lines);
  CandumpRecord record;
  while (true) {
    CandumpReadResult result = reader.next(record);
    if (result.status != CandumpReadStatus::record) {
      return result;
    }
    records.push_back(record);
  }
}

CandumpWriteStatus CandumpWriter::write(std::int64_t timestamp_ns, std::string_view interface,
                                        const CanFrame& frame, CanDirection direction)
{
  if (!format_candump_line(timestamp_ns, interface, frame, direction, line_)) {
    return CandumpWriteStatus::invalid_record;
  }
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  return out_ ? CandumpWriteStatus::ok : CandumpWriteStatus::stream_error;
}

}  // namespace pkc::hal
