// Cost per frame of what the recorder and the SocketCAN driver add to a servo cycle: writing and
// parsing one candump line, and one send + receive through SocketCanPort over a socketpair
// (the kernel path of a raw CAN socket is not measured: this machine has no CAN).

#include "hal/can/candump_log.hpp"
#include "hal/can/socketcan_port.hpp"

#include <benchmark/benchmark.h>

#include <sys/socket.h>
#include <unistd.h>

namespace {

pkc::hal::CanFrame rpdo()
{
  pkc::hal::CanFrame f;
  f.id = 0x201;
  f.length = 8;
  for (std::uint8_t i = 0; i < 8; ++i) {
    f.data[i] = static_cast<std::uint8_t>(0x11 * i);
  }
  return f;
}

void BM_FormatCandumpLine(benchmark::State& state)
{
  const pkc::hal::CanFrame f = rpdo();
  std::string line;
  line.reserve(pkc::hal::kCandumpMaxLineLength);
  std::int64_t t = 1436509052249713000;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pkc::hal::format_candump_line(t, "can0", f, pkc::hal::CanDirection::tx, line));
    t += 1000;
  }
}
BENCHMARK(BM_FormatCandumpLine)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_ParseCandumpLine(benchmark::State& state)
{
  const std::string line = "(1436509052.249713) can0 201#0011223344556677 T";
  pkc::hal::CandumpRecord record;
  record.interface.reserve(16);
  for (auto _ : state) {
    benchmark::DoNotOptimize(pkc::hal::parse_candump_line(line, record).status);
  }
}
BENCHMARK(BM_ParseCandumpLine)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_SocketCanSendReceiveOverSocketpair(benchmark::State& state)
{
  int fds[2];
  if (socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds) != 0) {
    state.SkipWithError("socketpair failed");
    return;
  }
  pkc::hal::SocketCanPort a(fds[0], {});
  pkc::hal::SocketCanPort b(fds[1], {});
  const pkc::hal::CanFrame f = rpdo();
  pkc::hal::CanFrame received;
  for (auto _ : state) {
    a.send(f);
    benchmark::DoNotOptimize(b.receive(received));
  }
}
BENCHMARK(BM_SocketCanSendReceiveOverSocketpair)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
