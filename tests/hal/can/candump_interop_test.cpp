// Interoperability of the project's candump logs with the tools that define the format:
// python-can's CanutilsLogReader and can-utils' log2asc read the project's logs, and the
// project's reader reads logs can-utils wrote (a checked-in asc2log fixture and a live
// log2asc -> asc2log round trip). Tests skip, saying why, when a tool is not installed.

#include "hal/can/candump_log.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace pkc::hal {
namespace {

// Paths found at configure time (tests/hal/can.cmake); empty when the tool was not found.
constexpr const char* kPython = PKC_PYTHON_WITH_CAN;
constexpr const char* kLog2asc = PKC_LOG2ASC;
constexpr const char* kAsc2log = PKC_ASC2LOG;
constexpr const char* kFixtureDir = PKC_CAN_FIXTURE_DIR;

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "pkc_can_" + name; }

std::string read_file(const std::string& path)
{
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a shell command; returns its exit status and its standard output.
int run(const std::string& command, std::string& output)
{
  output.clear();
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    return -1;
  }
  std::array<char, 512> buffer{};
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) {
    output += buffer.data();
  }
  return pclose(pipe);
}

CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> bytes)
{
  CanFrame f;
  f.id = id;
  f.length = static_cast<std::uint8_t>(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    f.data[i] = bytes[i];
  }
  return f;
}

// One frame of each kind the format has, on two interfaces, in both directions.
std::vector<CandumpRecord> sample_log()
{
  std::vector<CandumpRecord> log;
  const auto add = [&log](std::int64_t t_us, const char* interface, CanFrame f, CanDirection d) {
    f.timestamp_ns = t_us * 1000;
    log.push_back({t_us * 1000, interface, f, d});
  };
  add(1700000000000000, "can0", frame(0x000, {0x01, 0x00}), CanDirection::tx);  // NMT start all
  add(1700000000000250, "can0", frame(0x080, {}), CanDirection::tx);            // SYNC
  add(1700000000001000, "can1", frame(0x181, {0x37, 0x00, 0xA0, 0x86, 0x01, 0x00, 0x00, 0x00}), CanDirection::rx);
  CanFrame ext = frame(0x1FFFFFFF, {0xCA, 0xFE});
  ext.extended = true;
  add(1700000000001500, "can1", ext, CanDirection::rx);
  CanFrame rtr = frame(0x701, {});
  rtr.remote = true;
  rtr.length = 1;
  add(1700000000002000, "can0", rtr, CanDirection::tx);
  CanFrame fd = frame(0x123, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  fd.fd = true;
  fd.bitrate_switch = true;
  add(1700000000002500, "can1", fd, CanDirection::rx);
  return log;
}

std::string write_sample_log(const std::string& name)
{
  const std::string path = temp_path(name);
  std::ofstream out(path);
  CandumpWriter writer(out);
  for (const CandumpRecord& r : sample_log()) {
    EXPECT_EQ(writer.write(r), CandumpWriteStatus::ok);
  }
  return path;
}

std::vector<CandumpRecord> read_log(const std::string& path)
{
  std::ifstream in(path);
  std::vector<CandumpRecord> records;
  const CandumpReadResult result = read_candump_log(in, records);
  EXPECT_EQ(result.status, CandumpReadStatus::end_of_log) << result.message;
  return records;
}

TEST(CandumpInterop, PythonCanReadsTheProjectsLog)
{
  if (std::string(kPython).empty()) {
    GTEST_SKIP() << "no python3 with python-can found at configure time (Debian: apt install python3-can)";
  }
  const std::string path = write_sample_log("python.log");
  const std::string script =
      "import can,sys\n"
      "for m in can.CanutilsLogReader(sys.argv[1]):\n"
      "  print('%.6f %s %X %d %d %d %d %d %d %s' % (m.timestamp, m.channel, m.arbitration_id,"
      " m.is_extended_id, m.is_remote_frame, m.is_fd, m.bitrate_switch, m.is_rx, m.dlc, m.data.hex()))\n";
  const std::string script_path = temp_path("read_log.py");
  std::ofstream(script_path) << script;
  std::string output;
  ASSERT_EQ(run(std::string(kPython) + " " + script_path + " " + path, output), 0) << output;
  EXPECT_EQ(output,
            "1700000000.000000 can0 0 0 0 0 0 0 2 0100\n"
            "1700000000.000250 can0 80 0 0 0 0 0 0 \n"
            "1700000000.001000 can1 181 0 0 0 0 1 8 3700a08601000000\n"
            "1700000000.001500 can1 1FFFFFFF 1 0 0 0 1 2 cafe\n"
            "1700000000.002000 can0 701 0 1 0 0 0 1 \n"
            "1700000000.002500 can1 123 0 0 1 1 1 12 000102030405060708090a0b\n");
}

TEST(CandumpInterop, Log2ascReadsTheProjectsLog)
{
  if (std::string(kLog2asc).empty()) {
    GTEST_SKIP() << "log2asc (can-utils) not found at configure time (Debian: apt install can-utils)";
  }
  const std::string path = write_sample_log("log2asc.log");
  std::string output;
  ASSERT_EQ(run(std::string(kLog2asc) + " -I " + path + " can0 can1 2>&1", output), 0) << output;
  // Channel numbers follow the interface arguments (can0 -> 1, can1 -> 2); times are relative.
  EXPECT_NE(output.find("   0.000000 1  0               Tx   d 2 01 00"), std::string::npos) << output;
  EXPECT_NE(output.find("   0.000250 1  80              Tx   d 0"), std::string::npos) << output;
  EXPECT_NE(output.find("   0.001000 2  181             Rx   d 8 37 00 A0 86 01 00 00 00"), std::string::npos)
      << output;
  EXPECT_NE(output.find("   0.001500 2  1FFFFFFFx       Rx   d 2 CA FE"), std::string::npos) << output;
  EXPECT_NE(output.find("   0.002000 1  701             Tx   r 1"), std::string::npos) << output;
  EXPECT_NE(output.find("   0.002500 CANFD   2 Rx        123 "), std::string::npos) << output;
  EXPECT_NE(output.find(" 1 0 9 12 00 01 02 03 04 05 06 07 08 09 0A 0B "), std::string::npos) << output;
}

// Frames in the fixture's source log (tests/hal/can/fixtures), in order.
std::vector<CanFrame> fixture_frames()
{
  std::vector<CanFrame> frames;
  frames.push_back(frame(0x000, {0x01, 0x00}));
  frames.push_back(frame(0x080, {}));
  frames.push_back(frame(0x201, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88}));
  frames.push_back(frame(0x181, {0x37, 0x00, 0xA0, 0x86, 0x01, 0x00, 0x00, 0x00}));
  CanFrame ext = frame(0x1FFFFFFF, {0xCA, 0xFE});
  ext.extended = true;
  frames.push_back(ext);
  CanFrame rtr = frame(0x701, {});
  rtr.remote = true;
  rtr.length = 1;
  frames.push_back(rtr);
  CanFrame fd = frame(0x123, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  fd.fd = true;
  fd.bitrate_switch = true;
  frames.push_back(fd);
  CanFrame fd_empty = frame(0x7FF, {});
  fd_empty.fd = true;
  fd_empty.bitrate_switch = true;
  fd_empty.error_state_indicator = true;
  frames.push_back(fd_empty);
  // ASC keeps only "ErrorFrame"; asc2log writes it back as a bus error (CAN_ERR_BUSERROR).
  CanFrame error = frame(0x080, {0, 0, 0, 0, 0, 0, 0, 0});
  error.error = true;
  frames.push_back(error);
  return frames;
}

void expect_fixture_frames(const std::vector<CandumpRecord>& records)
{
  const std::vector<CanFrame> expected = fixture_frames();
  ASSERT_EQ(records.size(), expected.size());
  const std::array<const char*, 9> interfaces{"can0", "can0", "can0", "can1", "can1", "can0", "can1", "can1", "can0"};
  const std::array<std::int64_t, 9> offsets_us{0, 250, 500, 1000, 1500, 2000, 2500, 3000, 3500};
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(records[i].frame, expected[i]) << "record " << i;
    EXPECT_EQ(records[i].interface, interfaces[i]) << "record " << i;
    // asc2log rebases times on the current date; the microsecond spacing survives exactly.
    EXPECT_EQ(records[i].timestamp_ns - records[0].timestamp_ns, offsets_us[i] * 1000) << "record " << i;
  }
}

TEST(CandumpInterop, ReadsALogWrittenByAsc2log)
{
  // Fixture made on Debian 12 (can-utils 2020.11.0): log2asc -I src.log -O log2asc_written.asc
  // can0 can1, then asc2log -I log2asc_written.asc -O asc2log_written.log; its records carry " R"
  // and its last line has no newline, as asc2log writes them.
  const std::vector<CandumpRecord> records = read_log(std::string(kFixtureDir) + "/asc2log_written.log");
  expect_fixture_frames(records);
  for (const CandumpRecord& r : records) {
    if (!r.frame.error) {
      EXPECT_EQ(r.direction, CanDirection::rx);
    }
  }
}

TEST(CandumpInterop, ReadsWhatAsc2logWritesFromLog2ascOutput)
{
  if (std::string(kAsc2log).empty()) {
    GTEST_SKIP() << "asc2log (can-utils) not found at configure time (Debian: apt install can-utils)";
  }
  const std::string out_path = temp_path("asc2log_live.log");
  std::string output;
  ASSERT_EQ(run(std::string(kAsc2log) + " -I " + kFixtureDir + "/log2asc_written.asc -O " + out_path + " 2>&1",
                output),
            0)
      << output;
  expect_fixture_frames(read_log(out_path));
}

TEST(CandumpInterop, SurvivesARoundTripThroughLog2ascAndAsc2log)
{
  if (std::string(kLog2asc).empty() || std::string(kAsc2log).empty()) {
    GTEST_SKIP() << "log2asc / asc2log (can-utils) not found at configure time (Debian: apt install can-utils)";
  }
  const std::string path = write_sample_log("roundtrip.log");
  const std::string asc = temp_path("roundtrip.asc");
  const std::string back = temp_path("roundtrip_back.log");
  std::string output;
  ASSERT_EQ(run(std::string(kLog2asc) + " -I " + path + " -O " + asc + " can0 can1 2>&1", output), 0) << output;
  ASSERT_EQ(run(std::string(kAsc2log) + " -I " + asc + " -O " + back + " 2>&1", output), 0) << output;
  const std::vector<CandumpRecord> original = sample_log();
  const std::vector<CandumpRecord> returned = read_log(back);
  ASSERT_EQ(returned.size(), original.size()) << read_file(back);
  for (std::size_t i = 0; i < original.size(); ++i) {
    EXPECT_EQ(returned[i].frame, original[i].frame) << "record " << i;
    EXPECT_EQ(returned[i].interface, original[i].interface) << "record " << i;
    EXPECT_EQ(returned[i].direction, original[i].direction) << "record " << i;
    EXPECT_EQ(returned[i].timestamp_ns - returned[0].timestamp_ns,
              original[i].timestamp_ns - original[0].timestamp_ns)
        << "record " << i;
  }
}

}  // namespace
}  // namespace pkc::hal
