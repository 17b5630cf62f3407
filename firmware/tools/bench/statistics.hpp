#pragma once
// Order statistics of timing samples (benchmarks report medians and percentiles, never means alone).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace pkc::bench {

struct Summary {
  double median = 0.0;
  double p90 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  double min = 0.0;
  double mean = 0.0;
  double stddev = 0.0;
  std::size_t count = 0;
};

// Percentile by the nearest-rank method on a sorted copy: always one of the samples, so the p99
// of fewer than 100 samples is the maximum.
inline double percentile(std::vector<double> sorted, double p)
{
  if (sorted.empty()) {
    return 0.0;
  }
  std::sort(sorted.begin(), sorted.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

// Tables print a p99 only from this many samples on; below it the nearest rank is the maximum.
inline constexpr std::size_t kP99MinSamples = 100;

// The middle sample, or the mean of the two middle ones for an even count.
inline double median(std::vector<double> samples)
{
  if (samples.empty()) {
    return 0.0;
  }
  std::sort(samples.begin(), samples.end());
  const std::size_t half = samples.size() / 2;
  return samples.size() % 2 == 1 ? samples[half] : 0.5 * (samples[half - 1] + samples[half]);
}

inline Summary summarize(const std::vector<double>& samples)
{
  Summary s;
  s.count = samples.size();
  if (samples.empty()) {
    return s;
  }
  std::vector<double> sorted = samples;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.median = median(sorted);
  s.p90 = percentile(sorted, 90.0);
  s.p99 = percentile(sorted, 99.0);
  double sum = 0.0;
  for (double v : sorted) {
    sum += v;
  }
  s.mean = sum / static_cast<double>(sorted.size());
  double var = 0.0;
  for (double v : sorted) {
    var += (v - s.mean) * (v - s.mean);
  }
  s.stddev = sorted.size() > 1 ? std::sqrt(var / static_cast<double>(sorted.size() - 1)) : 0.0;
  return s;
}

}  // namespace pkc::bench
