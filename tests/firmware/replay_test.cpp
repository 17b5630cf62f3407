// Record and replay of a Panda session (firmware/tools/panda_session.hpp, pkc-replay): a recorded
// loopback run replays without a difference; a tampered frame is reported at exactly that frame;
// a malformed log is refused with the parser's line-numbered error and a clean exit status.

#include "firmware/tools/panda_session.hpp"
#include "tests/support/run_command.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace pkc::tools {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::run_command;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kRecordedNs = 500 * kMs;

// A fresh directory per test, removed afterwards.
class ReplayTest : public ::testing::Test {
protected:
  void SetUp() override
  {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("pkc_replay_test_" + std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Records kRecordedNs of `method` over the loopback; returns the log files (can0, can1).
  std::vector<fs::path> record(Method method, SessionResult* result = nullptr)
  {
    std::vector<fs::path> files;
    {
      LoopbackBackend backend;
      std::string error;
      EXPECT_TRUE(backend.record_to(dir_, std::string(method_option(method)) + "-", error)) << error;
      const SessionResult r = run_session(method, backend, kRecordedNs);
      EXPECT_TRUE(r.came_up);
      EXPECT_EQ(r.frames, kRecordedNs / kMs);
      EXPECT_EQ(backend.record_failures(), 0U);
      if (result != nullptr) {
        *result = r;
      }
      files = backend.recorded_files();
    }  // the recorder's files are closed here
    return files;
  }

  static std::vector<hal::CandumpRecord> read(const std::vector<fs::path>& files)
  {
    std::vector<hal::CandumpRecord> log;
    std::string error;
    EXPECT_TRUE(read_logs(files, log, error)) << error;
    return log;
  }

  static std::vector<std::string> lines_of(const fs::path& file)
  {
    std::ifstream in(file);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
      lines.push_back(line);
    }
    return lines;
  }

  static void write_lines(const fs::path& file, const std::vector<std::string>& lines)
  {
    std::ofstream out(file);
    for (const std::string& line : lines) {
      out << line << '\n';
    }
  }

  fs::path dir_;
};

std::size_t count_sent(const std::vector<hal::CandumpRecord>& log)
{
  std::size_t n = 0;
  for (const hal::CandumpRecord& r : log) {
    n += r.direction == hal::CanDirection::tx ? 1U : 0U;
  }
  return n;
}

// Record a run, replay its logs: every frame the master sends is the recorded one, and the same
// session ran (bring-up on the shifted clock, then the same ticks and the same figures).
TEST_F(ReplayTest, RecordedPkcRunsReplayWithoutADifference)
{
  for (const Method method : {Method::pkc, Method::pkc_nullspace}) {
    SCOPED_TRACE(method_option(method));
    SessionResult recorded;
    const std::vector<fs::path> files = record(method, &recorded);
    ASSERT_EQ(files.size(), 2U);
    const std::vector<hal::CandumpRecord> log = read(files);
    const ReplayResult replay = replay_session(method, log);
    EXPECT_FALSE(replay.first_difference.has_value());
    EXPECT_EQ(replay.frames_sent, count_sent(log));  // every recorded send made and compared
    EXPECT_EQ(replay.frames_received + replay.frames_sent, log.size());  // and every recorded frame fed back
    EXPECT_EQ(replay.session.frames, recorded.frames);
    EXPECT_EQ(replay.log_origin_ns + replay.session.ready_ns, recorded.ready_ns);
    EXPECT_GT(recorded.plans, 0U);
    EXPECT_EQ(replay.session.plans, recorded.plans);
    EXPECT_EQ(replay.session.m_min, recorded.m_min);
  }
}

// candump -l on the bus writes no direction: the master's frames are told by their CANopen ids.
TEST_F(ReplayTest, APlainCandumpLogWithoutDirectionsReplaysWithoutADifference)
{
  const std::vector<fs::path> files = record(Method::pkc);
  const std::vector<hal::CandumpRecord> with_directions = read(files);
  for (const fs::path& file : files) {
    std::vector<std::string> lines = lines_of(file);
    for (std::string& line : lines) {
      ASSERT_TRUE(line.ends_with(" T") || line.ends_with(" R")) << line;
      line.resize(line.size() - 2);
    }
    write_lines(file, lines);
  }
  const std::vector<hal::CandumpRecord> plain = read(files);
  ASSERT_EQ(plain.size(), with_directions.size());
  for (std::size_t i = 0; i < plain.size(); ++i) {
    ASSERT_EQ(plain[i].direction, with_directions[i].direction) << "record " << i;
  }
  const ReplayResult replay = replay_session(Method::pkc, plain);
  EXPECT_FALSE(replay.first_difference.has_value());
  EXPECT_EQ(replay.frames_sent, count_sent(with_directions));
}

TEST_F(ReplayTest, ATamperedRpdoDataByteIsTheFirstDifferenceAtExactlyThatFrame)
{
  const std::vector<fs::path> files = record(Method::pkc);
  const fs::path& can1 = files[1];
  std::vector<std::string> lines = lines_of(can1);
  // The 300th RPDO to node 6 (COB-ID 0x206, CiA 301 predefined connection set: 0x200 + node id)
  // after the drives came up: its byte 3 belongs to the target position.
  std::size_t tampered_line = 0;
  std::size_t sent_before = 0;
  int rpdos = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const bool sent = lines[i].ends_with(" T");
    if (sent && lines[i].find(" can1 206##") != std::string::npos && ++rpdos == 300) {
      tampered_line = i;
      break;
    }
    sent_before += sent ? 1U : 0U;
  }
  ASSERT_EQ(rpdos, 300);
  hal::CandumpRecord original;
  ASSERT_EQ(hal::parse_candump_line(lines[tampered_line], original).status, hal::CandumpLineStatus::record);
  hal::CandumpRecord tampered = original;
  tampered.frame.data[3] ^= 0x01;
  std::string text;
  ASSERT_TRUE(hal::format_candump_line(tampered.timestamp_ns, tampered.interface, tampered.frame, tampered.direction, text));
  text.pop_back();  // the newline
  lines[tampered_line] = text;
  write_lines(can1, lines);

  const ReplayResult replay = replay_session(Method::pkc, read(files));
  ASSERT_TRUE(replay.first_difference.has_value());
  const ReplayDifference& d = *replay.first_difference;
  EXPECT_EQ(d.bus, "can1");
  EXPECT_EQ(d.sent_index, sent_before);
  EXPECT_EQ(d.t_ns, original.timestamp_ns);  // the tick that sent it, on the log's clock
  ASSERT_TRUE(d.expected.has_value());
  EXPECT_EQ(d.expected->timestamp_ns, original.timestamp_ns);
  EXPECT_TRUE(d.expected->frame == tampered.frame);
  ASSERT_TRUE(d.actual.has_value());
  EXPECT_TRUE(*d.actual == original.frame);  // the master still sends what it sent when recorded
}

TEST_F(ReplayTest, ReplayingWithAnotherMethodReportsWhereTheMotionsPartWays)
{
  const std::vector<fs::path> files = record(Method::asc);
  const ReplayResult replay = replay_session(Method::rmrc, read(files));
  ASSERT_TRUE(replay.first_difference.has_value());
  // Both methods bring the drives up identically; the commands differ from the first tick on.
  ASSERT_TRUE(replay.first_difference->expected.has_value());
  EXPECT_EQ(replay.first_difference->expected->frame.id & 0x780U, 0x200U);  // an RPDO (target position)
  EXPECT_GE(replay.first_difference->t_ns, replay.log_origin_ns + replay.session.ready_ns);
}

TEST_F(ReplayTest, AMalformedLogLineGivesTheParsersLineNumberedError)
{
  const fs::path file = dir_ / "broken-can0.log";
  write_lines(file, {"(0000000000.021000) can0 701#00 R", "(0000000000.021000) can0 702#00 R",
                     "(0000000000.021000) can0 703#0 R"});
  std::vector<hal::CandumpRecord> log;
  std::string error;
  const std::vector<fs::path> files{file};
  EXPECT_FALSE(read_logs(files, log, error));
  EXPECT_EQ(error, file.string() + ": line 3: data has an odd number of hex digits");
}

TEST_F(ReplayTest, CandumpDropNoticesAreSkippedAndSummedOverTheLogs)
{
  const fs::path can0 = dir_ / "dropped-can0.log";
  const fs::path can1 = dir_ / "dropped-can1.log";
  write_lines(can0, {"(0000000000.021000) can0 701#00 R",
                     "DROPCOUNT: dropped 2 CAN frames on 'can0' socket (total drops 2)",
                     "(0000000000.022000) can0 702#00 R"});
  write_lines(can1, {"DROPCOUNT: dropped 1 CAN frame on 'can1' socket (total drops 1)", "(0000000000.021000) can1 705#00 R"});
  std::vector<hal::CandumpRecord> log;
  std::string error;
  std::uint64_t dropped = 0;
  const std::vector<fs::path> files{can0, can1};
  ASSERT_TRUE(read_logs(files, log, error, &dropped)) << error;
  EXPECT_EQ(log.size(), 3U);
  EXPECT_EQ(dropped, 3U);
}

// can-utils canplayer.c reads only lines that start with '(' and skips the others as comments.
TEST_F(ReplayTest, LinesThatDoNotStartWithAParenthesisAreSkippedAsCanplayerDoes)
{
  const fs::path file = dir_ / "commented-can0.log";
  write_lines(file, {"# recorded on the test rig", "(0000000000.021000) can0 701#00 R", "comment: the arm was homed",
                     " (0000000000.021500) can0 704#00 R", "DROPCOUNT: dropped 2 CAN frames on 'can0' socket (total drops 2)",
                     "(0000000000.022000) can0 702#00 R"});
  std::vector<hal::CandumpRecord> log;
  std::string error;
  std::uint64_t dropped = 0;
  const std::vector<fs::path> files{file};
  ASSERT_TRUE(read_logs(files, log, error, &dropped)) << error;
  ASSERT_EQ(log.size(), 2U);
  EXPECT_EQ(log[0].frame.id, 0x701U);
  EXPECT_EQ(log[1].frame.id, 0x702U);
  EXPECT_EQ(dropped, 2U);
}

#ifdef PKC_REPLAY_EXECUTABLE
// The method in a log name is the longest method name it starts with; a name with none is an
// input error, not a guess.
TEST_F(ReplayTest, TheToolTakesTheLongestMethodNameFromTheLogNames)
{
  for (const Method method : {Method::asc_planner, Method::pkc_nullspace}) {
    SCOPED_TRACE(method_option(method));
    const std::vector<fs::path> files = record(method);
    const CommandResult r = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " " + files[0].string() + " " +
                                        files[1].string());
    EXPECT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find(std::string("pkc-replay: ") + method_label(method) + ", "), std::string::npos) << r.output;
    // One combined log named <method>.log.
    const fs::path combined = dir_ / (std::string(method_option(method)) + ".log");
    std::vector<std::string> lines = lines_of(files[0]);
    for (const std::string& line : lines_of(files[1])) {
      lines.push_back(line);
    }
    write_lines(combined, lines);
    const CommandResult one = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " " + combined.string());
    EXPECT_EQ(one.exit_status, 0) << one.output;
    EXPECT_NE(one.output.find(std::string("pkc-replay: ") + method_label(method) + ", "), std::string::npos)
        << one.output;
  }
}

TEST_F(ReplayTest, TheToolRefusesALogNameWithoutAMethodWithStatusTwo)
{
  const std::vector<fs::path> files = record(Method::pkc);
  const fs::path renamed = dir_ / "candump-2024-01-01_120000.log";
  fs::rename(files[0], renamed);
  const CommandResult r = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " " + renamed.string() + " " +
                                      files[1].string());
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("pkc-replay: cannot tell the method from the log name 'candump-2024-01-01_120000.log'"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--method"), std::string::npos) << r.output;
  const CommandResult given = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " --method pkc " + renamed.string() +
                                          " " + files[1].string());
  EXPECT_EQ(given.exit_status, 0) << given.output;
}

TEST_F(ReplayTest, TheToolRefusesLogsOfOtherInterfacesWithStatusTwoAndNamesThem)
{
  const std::vector<fs::path> files = record(Method::asc);
  for (const fs::path& file : files) {
    std::vector<std::string> lines = lines_of(file);
    for (std::string& line : lines) {
      const std::size_t bus = line.find(" can");
      ASSERT_NE(bus, std::string::npos) << line;
      line.replace(bus, 4, " vcan");
    }
    write_lines(file, lines);
  }
  const CommandResult r = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " " + files[0].string() + " " +
                                      files[1].string());
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("pkc-replay: the logs hold the interfaces vcan0, vcan1; a Panda replay needs exactly can0, "
                          "can1"),
            std::string::npos)
      << r.output;
  const CommandResult one_bus = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " --method asc " + files[0].string());
  EXPECT_EQ(one_bus.exit_status, 2) << one_bus.output;
}

TEST_F(ReplayTest, TheToolExitsCleanlyWithStatusTwoOnAMalformedLine)
{
  const fs::path file = dir_ / "broken-can0.log";
  write_lines(file, {"(0000000000.021000) can0 701#00 R", "(0000000000.021000) can0 702#00 R",
                     "(0000000000.021000) can0 703#0 R"});
  const CommandResult r = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " --method pkc " + file.string());
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.output, "pkc-replay: " + file.string() + ": line 3: data has an odd number of hex digits\n");
}

TEST_F(ReplayTest, TheToolSaysNoDifferenceOrPrintsTheFirstOneAndExitsNonZero)
{
  const std::vector<fs::path> files = record(Method::asc);
  const std::string logs = files[0].string() + " " + files[1].string();
  const CommandResult same = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " " + logs);  // method from the names
  EXPECT_EQ(same.exit_status, 0) << same.output;
  EXPECT_NE(same.output.find("\nno difference over "), std::string::npos) << same.output;
  const CommandResult other = run_command(std::string(PKC_REPLAY_EXECUTABLE) + " --method rmrc " + logs);
  EXPECT_EQ(other.exit_status, 1) << other.output;
  EXPECT_NE(other.output.find("\nfirst difference at log time "), std::string::npos) << other.output;
  EXPECT_NE(other.output.find("\n  expected: can0 201##"), std::string::npos) << other.output;
}
#endif

#ifdef PKC_DEMO_EXECUTABLE
// Shorter than one 1 ms servo period rounds to zero ticks: nothing would run.
TEST(PkcDemo, ADurationShorterThanOneServoPeriodIsRefused)
{
  for (const char* duration : {"1e-10", "0.0009", "0", "-1", "3601", "abc"}) {
    const CommandResult r = run_command(std::string(PKC_DEMO_EXECUTABLE) + " --method rmrc --duration " + duration);
    EXPECT_EQ(r.exit_status, 2) << duration << "\n" << r.output;
    EXPECT_NE(r.output.find("pkc-demo: --duration needs seconds in [0.001, 3600]"), std::string::npos)
        << duration << "\n" << r.output;
  }
  const CommandResult one_tick = run_command(std::string(PKC_DEMO_EXECUTABLE) + " --method rmrc --duration 0.001");
  EXPECT_EQ(one_tick.exit_status, 0) << one_tick.output;
}
#endif

}  // namespace
}  // namespace pkc::tools
