// The run report (firmware/tools/run_report.hpp): its histogram accounts for every sample, and
// the JSON form carries each task's statistics, the figures and the machine.

#include "firmware/tools/run_report.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <limits>
#include <sstream>

namespace pkc::tools {
namespace {

SessionResult sample_run()
{
  SessionResult r;
  r.method = Method::pkc;
  r.came_up = true;
  r.frames = 101;
  r.m0 = 0.08;
  r.m_min = 0.044;
  r.plans = 7;
  r.deadline_misses = 1;
  for (int i = 0; i < 100; ++i) {
    r.stats.servo.record(1'000);
  }
  r.stats.servo.record(1'000'000);
  r.stats.mpc_cycle.record(600'000);
  return r;
}

TEST(RunReport, OctaveHistogramCountsEverySampleInTheOctaveThatHoldsIt)
{
  const SessionResult r = sample_run();
  const std::vector<HistogramBin> bins = octave_histogram(r.stats.servo);
  std::uint64_t total = 0;
  for (const HistogramBin& b : bins) {
    total += b.count;
  }
  EXPECT_EQ(total, 101U);
  ASSERT_FALSE(bins.empty());
  EXPECT_EQ(bins.front().lower_ns, 512);  // 1000 ns lies in [2^9, 2^10 - 1]
  EXPECT_EQ(bins.front().upper_ns, 1023);
  EXPECT_EQ(bins.front().count, 100U);
  EXPECT_EQ(bins.back().lower_ns, 524'288);  // 1 ms lies in [2^19, 2^20 - 1]
  EXPECT_EQ(bins.back().count, 1U);
  EXPECT_EQ(bins.size(), 11U);  // octaves 10 .. 20, the empty ones between included
}

// The histogram's top bucket is open-ended (every duration from 2^40 - 2^35 ns on), so the octave
// that holds it reaches to the largest duration instead of ending at 2^40 - 1.
TEST(RunReport, TheLastOctaveHoldsEveryDurationBeyondTheHistogramsRange)
{
  firmware::ExecutionStats stats;
  stats.record(std::int64_t{1} << 50);
  const std::vector<HistogramBin> bins = octave_histogram(stats);
  ASSERT_EQ(bins.size(), 1U);
  EXPECT_LE(bins.back().lower_ns, std::int64_t{1} << 50);
  EXPECT_EQ(bins.back().upper_ns, std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(bins.back().count, 1U);
}

TEST(RunReport, JsonHoldsTheFiguresEachTasksStatisticsAndTheMachine)
{
  RunReport report;
  report.title = "t";
  report.machine = "host test";
  report.runs.push_back(sample_run());
  std::ostringstream out;
  write_json(report, out);
  const nlohmann::json j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["machine"], "host test");
  const nlohmann::json& run = j["runs"][0];
  EXPECT_EQ(run["method"], "pkc");
  EXPECT_EQ(run["plans"], 7);
  EXPECT_EQ(run["deadline_misses"], 1);
  EXPECT_DOUBLE_EQ(run["m_min_fraction_of_m0"].get<double>(), 0.044 / 0.08);
  const nlohmann::json& servo = run["execution_time"]["servo"];
  EXPECT_EQ(servo["count"], 101);
  EXPECT_EQ(servo["min_ns"], 1'000);
  EXPECT_EQ(servo["max_ns"], 1'000'000);
  // The median is a histogram bucket's upper edge: 1000 ns within the 1/16 resolution.
  EXPECT_GE(servo["median_ns"].get<std::int64_t>(), 1'000);
  EXPECT_LE(servo["median_ns"].get<std::int64_t>(), 1'063);
  EXPECT_EQ(run["execution_time"]["mpc_cycle"]["median_ns"], 600'000);  // a single sample reports itself
  EXPECT_EQ(run["execution_time"]["mpc_slice"]["count"], 0);
}

TEST(RunReport, MarkdownHasARowPerMethodAndATimingTablePerRun)
{
  RunReport report;
  report.title = "t";
  report.runs.push_back(sample_run());
  std::ostringstream out;
  write_markdown(report, out);
  const std::string md = out.str();
  EXPECT_NE(md.find("\n| PKC (MPC) | 0.0800 | 0.0440 | 55.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("\n| servo (per 1 ms tick"), std::string::npos) << md;
  EXPECT_EQ(md.find("| mpc_slice"), std::string::npos) << md;  // a task without samples has no row
}

}  // namespace
}  // namespace pkc::tools
