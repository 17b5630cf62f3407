// libFuzzer target for the candump log reader: any bytes must parse or fail with a line-numbered
// message, never crash; and every record it accepts must write back and re-read unchanged
// (timestamps to the microsecond the format keeps).

#include "hal/can/candump_log.hpp"

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

namespace {

void check_round_trip(const pkc::hal::CandumpRecord& record)
{
  std::string line;
  if (!pkc::hal::format_candump_line(record.timestamp_ns, record.interface, record.frame, record.direction, line)) {
    __builtin_trap();  // the reader accepted a record the writer cannot express
  }
  pkc::hal::CandumpRecord again;
  if (pkc::hal::parse_candump_line(line, again).status != pkc::hal::CandumpLineStatus::record ||
      !(again.frame == record.frame) || again.interface != record.interface ||
      again.direction != record.direction || again.timestamp_ns != record.timestamp_ns / 1000 * 1000) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  pkc::hal::CandumpReader reader(in);
  pkc::hal::CandumpRecord record;
  std::size_t last_line = 0;
  while (true) {
    const pkc::hal::CandumpReadResult result = reader.next(record);
    if (result.status == pkc::hal::CandumpReadStatus::end_of_log ||
        result.status == pkc::hal::CandumpReadStatus::stream_error) {
      break;
    }
    if (result.line <= last_line) {
      __builtin_trap();  // line numbers must advance
    }
    last_line = result.line;
    if (result.status == pkc::hal::CandumpReadStatus::record) {
      check_round_trip(record);
    } else if (result.message.rfind("line " + std::to_string(result.line) + ": ", 0) != 0) {
      __builtin_trap();  // errors name their line
    }
  }
  return 0;
}
