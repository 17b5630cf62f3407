// The order statistics pkc-bench reports (firmware/tools/bench/statistics.hpp): the median is the
// standard one (the mean of the two middle samples for an even count), percentiles are nearest
// rank, so they are always one of the samples.

#include "firmware/tools/bench/statistics.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace pkc::bench {
namespace {

TEST(BenchStatistics, TheMedianOfAnEvenCountIsTheMeanOfTheTwoMiddleSamples)
{
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(summarize({4.0, 1.0, 3.0, 2.0}).median, 2.5);
  EXPECT_EQ(summarize({1.0, 10.0}).median, 5.5);
}

TEST(BenchStatistics, TheMedianOfAnOddCountIsTheMiddleSample)
{
  EXPECT_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(summarize({7.0}).median, 7.0);
}

TEST(BenchStatistics, NoSamplesSummarizeToZero)
{
  EXPECT_EQ(median({}), 0.0);
  const Summary s = summarize({});
  EXPECT_EQ(s.count, 0U);
  EXPECT_EQ(s.median, 0.0);
  EXPECT_EQ(s.p99, 0.0);
}

// The samples 1, 2, ..., n.
std::vector<double> one_to(int n)
{
  std::vector<double> samples;
  for (int i = 1; i <= n; ++i) {
    samples.push_back(i);
  }
  return samples;
}

// Nearest rank: the smallest sample with at least p % of the samples at or below it.
TEST(BenchStatistics, PercentilesAreNearestRankSamples)
{
  const std::vector<double> hundred = one_to(100);
  EXPECT_EQ(percentile(hundred, 90.0), 90.0);
  EXPECT_EQ(percentile(hundred, 99.0), 99.0);
  const Summary s = summarize(hundred);
  EXPECT_EQ(s.p90, 90.0);
  EXPECT_EQ(s.p99, 99.0);
  EXPECT_EQ(s.max, 100.0);
  EXPECT_EQ(s.median, 50.5);
}

// Why the tables print no p99 below kP99MinSamples: there it is the maximum.
TEST(BenchStatistics, TheP99OfFewerThanAHundredSamplesIsTheMaximum)
{
  const std::vector<double> sixty = one_to(60);
  EXPECT_EQ(summarize(sixty).p99, summarize(sixty).max);
  EXPECT_EQ(kP99MinSamples, 100U);
}

TEST(BenchStatistics, TheStandardDeviationIsTheSampleOne)
{
  const Summary s = summarize({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.stddev, 1.2909944487358056, 1e-15);  // sqrt(5/3), divided by n - 1
}

}  // namespace
}  // namespace pkc::bench
