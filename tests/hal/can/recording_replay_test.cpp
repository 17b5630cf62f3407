// RecordingCanPort logs what crosses any port; ReplayCanPort plays a log back under a virtual
// clock and checks what the program sends against what it sent when recorded.

#include "hal/can/recording_can_port.hpp"
#include "hal/can/replay_can_port.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <sstream>
#include <vector>

namespace pkc::hal {
namespace {

// A port whose bus is a queue the test fills; remembers what was sent.
class QueuePort final : public CanPort {
public:
  CanIoResult send(const CanFrame& frame) override
  {
    if (refuse_sends) {
      return CanIoResult::would_block;
    }
    sent.push_back(frame);
    return CanIoResult::ok;
  }
  CanIoResult receive(CanFrame& frame) override
  {
    if (incoming.empty()) {
      return CanIoResult::would_block;
    }
    frame = incoming.front();
    incoming.pop_front();
    return CanIoResult::ok;
  }
  [[nodiscard]] CanPortStatus status() const override { return {}; }
  [[nodiscard]] bool supports_fd() const override { return true; }

  std::deque<CanFrame> incoming;
  std::vector<CanFrame> sent;
  bool refuse_sends = false;
};

CanFrame frame(std::uint32_t id, std::uint8_t byte0, std::int64_t timestamp_ns = 0)
{
  CanFrame f;
  f.id = id;
  f.length = 1;
  f.data[0] = byte0;
  f.timestamp_ns = timestamp_ns;
  return f;
}

std::vector<CandumpRecord> parse(const std::string& text)
{
  std::istringstream in(text);
  std::vector<CandumpRecord> records;
  const CandumpReadResult result = read_candump_log(in, records);
  EXPECT_EQ(result.status, CandumpReadStatus::end_of_log) << result.message;
  return records;
}

TEST(RecordingCanPort, LogsSentFramesAtClockTimeAndReceivedFramesAtTheirStamp)
{
  QueuePort bus;
  std::ostringstream log;
  CandumpWriter writer(log);
  VirtualClock clock;
  RecordingCanPort port(bus, writer, "can1", clock.source());

  clock.set(1'000'000);
  ASSERT_EQ(port.send(frame(0x080, 0x00)), CanIoResult::ok);
  bus.incoming.push_back(frame(0x181, 0x37, 1'250'000));
  clock.set(2'000'000);
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);

  EXPECT_EQ(log.str(),
            "(0000000000.001000) can1 080#00 T\n"
            "(0000000000.001250) can1 181#37 R\n");
  EXPECT_EQ(port.frames_logged(), 2U);
  EXPECT_EQ(bus.sent.size(), 1U);
}

TEST(RecordingCanPort, CanStampReceivedFramesWithItsClock)
{
  QueuePort bus;
  std::ostringstream log;
  CandumpWriter writer(log);
  VirtualClock clock;
  RecordingCanPort port(bus, writer, "can0", clock.source(), RecordedRxTime::clock);
  bus.incoming.push_back(frame(0x181, 0x37, 123));
  clock.set(5'000);
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_EQ(log.str(), "(0000000000.000005) can0 181#37 R\n");
}

TEST(RecordingCanPort, DoesNotLogFramesThePortRefused)
{
  QueuePort bus;
  bus.refuse_sends = true;
  std::ostringstream log;
  CandumpWriter writer(log);
  VirtualClock clock;
  RecordingCanPort port(bus, writer, "can0", clock.source());
  EXPECT_EQ(port.send(frame(0x201, 1)), CanIoResult::would_block);
  EXPECT_TRUE(log.str().empty());
  EXPECT_EQ(port.frames_logged(), 0U);
}

TEST(ReplayCanPort, DeliversEachFrameOnlyOnceTheClockReachesItsTime)
{
  const std::vector<CandumpRecord> log = parse(
      "(1700000000.000000) can0 181#01 R\n"
      "(1700000000.001000) can0 181#02 R\n"
      "(1700000000.001000) can0 281#03 R\n");
  VirtualClock clock;
  ReplayCanPort port(log, {.log_interface = "can0", .log_time_at_clock_zero_ns = first_timestamp_ns(log)},
                     clock.source());
  CanFrame f;
  ASSERT_EQ(port.receive(f), CanIoResult::ok);
  EXPECT_EQ(f, frame(0x181, 0x01));
  EXPECT_EQ(f.timestamp_ns, 0);
  EXPECT_EQ(port.receive(f), CanIoResult::would_block);

  clock.set(999'999);
  EXPECT_EQ(port.receive(f), CanIoResult::would_block);
  clock.set(1'000'000);
  ASSERT_EQ(port.receive(f), CanIoResult::ok);
  EXPECT_EQ(f, frame(0x181, 0x02));
  EXPECT_EQ(f.timestamp_ns, 1'000'000);
  ASSERT_EQ(port.receive(f), CanIoResult::ok);
  EXPECT_EQ(f, frame(0x281, 0x03));
  EXPECT_TRUE(port.all_received());
  EXPECT_EQ(port.receive(f), CanIoResult::would_block);
  EXPECT_EQ(port.status().rx_frames, 3U);
}

TEST(ReplayCanPort, PlaysOnlyItsMappedInterfaceAndNotTheSentFrames)
{
  const std::vector<CandumpRecord> log = parse(
      "(0.000100) can0 080# T\n"
      "(0.000200) can0 181#0A R\n"
      "(0.000300) can1 182#0B R\n"
      "(0.000400) can1 183#0C\n");
  VirtualClock clock;
  clock.set(1'000'000);
  ReplayCanPort bus1(log, {.log_interface = "can1"}, clock.source());
  CanFrame f;
  ASSERT_EQ(bus1.receive(f), CanIoResult::ok);
  EXPECT_EQ(f.id, 0x182U);
  ASSERT_EQ(bus1.receive(f), CanIoResult::ok);  // no direction: a plain candump log line
  EXPECT_EQ(f.id, 0x183U);
  EXPECT_EQ(bus1.receive(f), CanIoResult::would_block);

  ReplayCanPort bus0(log, {.log_interface = "can0"}, clock.source());
  ASSERT_EQ(bus0.receive(f), CanIoResult::ok);
  EXPECT_EQ(f.id, 0x181U);
  EXPECT_EQ(bus0.receive(f), CanIoResult::would_block);
}

TEST(ReplayCanPort, SendingTheRecordedFramesLeavesNoMismatch)
{
  const std::vector<CandumpRecord> log = parse(
      "(0.000100) can0 080# T\n"
      "(0.000150) can1 201#99 T\n"
      "(0.000200) can0 201#01 T\n");
  VirtualClock clock;
  ReplayCanPort port(log, {.log_interface = "can0"}, clock.source());
  EXPECT_EQ(port.unsent_expected(), 2U);
  CanFrame sync;
  sync.id = 0x080;
  EXPECT_EQ(port.send(sync), CanIoResult::ok);
  EXPECT_EQ(port.send(frame(0x201, 0x01)), CanIoResult::ok);
  EXPECT_FALSE(port.first_mismatch().has_value());
  EXPECT_EQ(port.unsent_expected(), 0U);
}

TEST(ReplayCanPort, ReportsTheFirstSentFrameThatDiffersFromTheLog)
{
  const std::vector<CandumpRecord> log = parse(
      "(0.000100) can0 201#01 T\n"
      "(0.000200) can0 201#02 T\n"
      "(0.000300) can0 201#03 T\n");
  VirtualClock clock;
  ReplayCanPort port(log, {.log_interface = "can0"}, clock.source());
  EXPECT_EQ(port.send(frame(0x201, 0x01)), CanIoResult::ok);
  EXPECT_EQ(port.send(frame(0x201, 0x07)), CanIoResult::ok);
  EXPECT_EQ(port.send(frame(0x201, 0x08)), CanIoResult::ok);
  ASSERT_TRUE(port.first_mismatch().has_value());
  const ReplayMismatch& m = *port.first_mismatch();
  EXPECT_EQ(m.sent_index, 1U);
  ASSERT_TRUE(m.expected.has_value());
  EXPECT_EQ(m.expected->frame, frame(0x201, 0x02));
  EXPECT_EQ(m.expected->timestamp_ns, 200'000);
  EXPECT_EQ(m.actual, frame(0x201, 0x07));
}

TEST(ReplayCanPort, ASendBeyondTheLogIsAMismatch)
{
  const std::vector<CandumpRecord> log = parse("(0.000100) can0 201#01 T\n");
  VirtualClock clock;
  ReplayCanPort port(log, {.log_interface = "can0"}, clock.source());
  EXPECT_EQ(port.send(frame(0x201, 0x01)), CanIoResult::ok);
  EXPECT_EQ(port.send(frame(0x201, 0x02)), CanIoResult::ok);
  ASSERT_TRUE(port.first_mismatch().has_value());
  EXPECT_EQ(port.first_mismatch()->sent_index, 1U);
  EXPECT_FALSE(port.first_mismatch()->expected.has_value());
}

TEST(ReplayCanPort, ReplayedBusOffErrorFrameTakesThePortOffTheBusUntilRestart)
{
  const std::vector<CandumpRecord> log = parse(
      "(0.000100) can0 20000040#0000000000000000\n"
      "(0.000200) can0 20000100#0000000000000000\n");
  VirtualClock clock;
  ReplayCanPort port(log, {.log_interface = "can0"}, clock.source());
  CanFrame f;
  clock.set(100'000);
  EXPECT_EQ(port.receive(f), CanIoResult::would_block);
  EXPECT_EQ(port.status().state, CanBusState::bus_off);
  EXPECT_EQ(port.send(frame(0x201, 1)), CanIoResult::bus_off);
  clock.set(200'000);
  EXPECT_EQ(port.receive(f), CanIoResult::would_block);
  EXPECT_EQ(port.status().state, CanBusState::error_active);
  EXPECT_EQ(port.status().error_frames, 2U);
}

TEST(ReplayCanPort, AReplayedFrameAfterBusOffEndsBusOff)
{
  const std::vector<CandumpRecord> log = parse(
      "(0.000100) can0 20000040#0000000000000000\n"
      "(0.000200) can0 181#01 R\n");
  VirtualClock clock;
  clock.set(200'000);
  ReplayCanPort port(log, {.log_interface = "can0"}, clock.source());
  CanFrame f;
  ASSERT_EQ(port.receive(f), CanIoResult::ok);
  EXPECT_EQ(f.id, 0x181U);
  EXPECT_EQ(port.status().state, CanBusState::error_active);
  EXPECT_EQ(port.send(frame(0x201, 1)), CanIoResult::ok);
}

TEST(ReplayCanPort, ARecordedRunReplaysBitExactly)
{
  // Record a short exchange on a queue bus, then replay the log: the same frames arrive at the
  // same clock times and the same sends match.
  QueuePort bus;
  std::ostringstream text;
  CandumpWriter writer(text);
  VirtualClock clock;
  RecordingCanPort recorder(bus, writer, "can0", clock.source(), RecordedRxTime::clock);
  std::vector<CanFrame> received_live;
  for (int tick = 0; tick < 20; ++tick) {
    clock.set(static_cast<std::int64_t>(tick) * 1'000'000);
    bus.incoming.push_back(frame(0x181, static_cast<std::uint8_t>(tick)));
    CanFrame f;
    while (recorder.receive(f) == CanIoResult::ok) {
      f.timestamp_ns = clock.now_ns();
      received_live.push_back(f);
    }
    ASSERT_EQ(recorder.send(frame(0x201, static_cast<std::uint8_t>(2 * tick))), CanIoResult::ok);
  }
  const std::vector<CandumpRecord> log = parse(text.str());
  ASSERT_EQ(log.size(), 40U);

  VirtualClock replay_clock;
  ReplayCanPort replay(log, {.log_interface = "can0"}, replay_clock.source());
  std::vector<CanFrame> received_replay;
  for (int tick = 0; tick < 20; ++tick) {
    replay_clock.set(static_cast<std::int64_t>(tick) * 1'000'000);
    CanFrame f;
    while (replay.receive(f) == CanIoResult::ok) {
      received_replay.push_back(f);
    }
    ASSERT_EQ(replay.send(frame(0x201, static_cast<std::uint8_t>(2 * tick))), CanIoResult::ok);
  }
  ASSERT_EQ(received_replay.size(), received_live.size());
  for (std::size_t i = 0; i < received_live.size(); ++i) {
    EXPECT_EQ(received_replay[i], received_live[i]);
    EXPECT_EQ(received_replay[i].timestamp_ns, received_live[i].timestamp_ns);
  }
  EXPECT_FALSE(replay.first_mismatch().has_value());
  EXPECT_TRUE(replay.all_received());
}

TEST(FirstTimestamp, IsTheEarliestRecordOrZero)
{
  EXPECT_EQ(first_timestamp_ns({}), 0);
  const std::vector<CandumpRecord> log = parse("(5.000000) can0 001#\n(3.000000) can1 001#\n(4.000000) can0 001#\n");
  EXPECT_EQ(first_timestamp_ns(log), 3'000'000'000);
}

}  // namespace
}  // namespace pkc::hal
