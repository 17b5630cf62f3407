// The executive's fixed-size parts: the schedule check, execution-time statistics, event log.

#include "firmware/executive/event_log.hpp"
#include "firmware/executive/execution_stats.hpp"
#include "firmware/executive/schedule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <type_traits>
#include <vector>

namespace pkc::firmware {
namespace {

TEST(Schedule, DefaultScheduleIsValid)
{
  static_assert(default_schedule().validate() == ScheduleStatus::ok);
  EXPECT_EQ(default_schedule().frames_per_major(), 100);
  EXPECT_EQ(default_schedule(50'000'000).frames_per_major(), 50);
}

TEST(Schedule, RejectsAPeriodOffTheMinorFrameGrid)
{
  Schedule s = default_schedule();
  s.tasks[1].period_ns = 100'500'000;
  EXPECT_EQ(s.validate(), ScheduleStatus::period_not_on_minor_grid);
}

TEST(Schedule, RejectsAnMpcWithPriorityOverTheServo)
{
  Schedule s = default_schedule();
  s.tasks[1].priority = 5;
  EXPECT_EQ(s.validate(), ScheduleStatus::servo_not_highest_priority);
}

TEST(Schedule, RejectsATaskTableOutOfOrderAndAnMpcWithoutWorkUnits)
{
  Schedule swapped = default_schedule();
  swapped.tasks[0].id = TaskId::mpc;
  EXPECT_EQ(swapped.validate(), ScheduleStatus::task_table_out_of_order);
  Schedule idle = default_schedule();
  idle.tasks[1].budget_work_units = 0;
  EXPECT_EQ(idle.validate(), ScheduleStatus::mpc_without_work_budget);
}

TEST(ExecutionStats, BucketsTileEveryDurationWithRelativeWidthAtMostOneSixteenthUpTo2To40Ns)
{
  const unsigned long long top = (1ULL << ExecutionStats::kMaxExponent) - 1;
  for (std::uint64_t d : {0ULL, 1ULL, 15ULL, 16ULL, 17ULL, 31ULL, 32ULL, 1000ULL, 123'456'789ULL, top}) {
    const int b = ExecutionStats::bucket_of(d);
    ASSERT_LT(b, ExecutionStats::kBuckets);
    EXPECT_LE(ExecutionStats::lower_edge(b), d);
    EXPECT_GE(ExecutionStats::upper_edge(b), d);
    if (b + 1 < ExecutionStats::kBuckets) {
      EXPECT_EQ(ExecutionStats::lower_edge(b + 1), ExecutionStats::upper_edge(b) + 1) << d;
      const double width = static_cast<double>(ExecutionStats::upper_edge(b) - ExecutionStats::lower_edge(b));
      EXPECT_LE(width, static_cast<double>(ExecutionStats::lower_edge(b)) / 16.0 + 1e-9) << d;
    }
  }
  EXPECT_EQ(ExecutionStats::bucket_of(top), ExecutionStats::kBuckets - 1);
  EXPECT_EQ(ExecutionStats::bucket_of(top + 1), ExecutionStats::kBuckets - 1);
  EXPECT_EQ(ExecutionStats::bucket_of(~0ULL), ExecutionStats::kBuckets - 1);
  EXPECT_EQ(ExecutionStats::upper_edge(ExecutionStats::kBuckets - 1), ~0ULL);
}

// A duration beyond the buckets' range still reports itself: percentiles are clamped to [min, max].
TEST(ExecutionStats, ADurationBeyondTheTopBucketReportsItselfExactly)
{
  ExecutionStats stats;
  stats.record(std::int64_t{1} << 50);
  EXPECT_EQ(stats.median_ns(), std::int64_t{1} << 50);
  EXPECT_EQ(stats.max_ns(), std::int64_t{1} << 50);
}

// The counters are 64-bit: a 1 kHz servo's ticks, all in one bucket, would wrap 32-bit ones after
// 49.7 days (too many samples to record in a test).
static_assert(std::is_same_v<ExecutionStats::Counter, std::uint64_t>);

TEST(ExecutionStats, MedianAndP99AreWithinOneSixteenthOfTheExactOrderStatistics)
{
  ExecutionStats stats;
  std::vector<std::int64_t> samples;
  for (int i = 1; i <= 1000; ++i) {
    samples.push_back(static_cast<std::int64_t>(i) * 997 % 50'000 + 2'000);  // 2..52 us, shuffled
  }
  for (std::int64_t s : samples) {
    stats.record(s);
  }
  std::sort(samples.begin(), samples.end());
  EXPECT_EQ(stats.count(), 1000U);
  EXPECT_EQ(stats.min_ns(), samples.front());
  EXPECT_EQ(stats.max_ns(), samples.back());
  double sum = 0.0;  // exact: integers far below 2^53
  for (std::int64_t s : samples) {
    sum += static_cast<double>(s);
  }
  EXPECT_EQ(stats.mean_ns(), sum / 1000.0);  // the run report prints the mean
  const auto exact_median = static_cast<double>(samples[499]);
  const auto exact_p99 = static_cast<double>(samples[989]);
  EXPECT_NEAR(static_cast<double>(stats.median_ns()), exact_median, exact_median / 16.0);
  EXPECT_NEAR(static_cast<double>(stats.p99_ns()), exact_p99, exact_p99 / 16.0);
}

TEST(ExecutionStats, OneSampleReportsItselfExactly)
{
  ExecutionStats stats;
  stats.record(12'345);
  EXPECT_EQ(stats.median_ns(), 12'345);
  EXPECT_EQ(stats.p99_ns(), 12'345);
}

TEST(EventLog, KeepsTheNewestEventsAndCountsEveryKind)
{
  EventLog<4> log;
  for (std::uint32_t i = 0; i < 6; ++i) {
    log.record(i, EventKind::plan_published, i);
  }
  log.record(6, EventKind::fallback_asc);
  EXPECT_EQ(log.size(), 4U);
  EXPECT_EQ(log.dropped(), 3U);
  EXPECT_EQ(log[0].detail, 3U);
  EXPECT_EQ(log[3].kind, EventKind::fallback_asc);
  EXPECT_EQ(log.total(EventKind::plan_published), 6U);
  EXPECT_EQ(log.total(EventKind::fallback_asc), 1U);
}

}  // namespace
}  // namespace pkc::firmware
