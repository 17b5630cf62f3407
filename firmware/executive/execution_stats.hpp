#pragma once
// Execution-time statistics of one task in fixed storage: count, min, max, sum and a log-linear
// histogram (16 sub-buckets per power of two of nanoseconds, as HdrHistogram does with 4 bits of
// precision), so median and p99 are known to within 1/16 = 6.25 % of the value without keeping
// samples. Durations from 2^40 ns (18 minutes) on share the top bucket: no task of the schedule
// comes near it, and the counters are 64-bit, so a bucket that counts every tick of a 1 kHz
// servo does not wrap (32-bit ones did after 49.7 days).

#include <array>
#include <bit>
#include <cstdint>
#include <limits>

namespace pkc::firmware {

class ExecutionStats {
public:
  using Counter = std::uint64_t;
  static constexpr int kSubBuckets = 16;
  static constexpr int kMaxExponent = 40;  // the top bucket holds [2^40 - 2^35, max]
  static constexpr int kBuckets = (kMaxExponent - 3) * kSubBuckets;

  void record(std::int64_t duration_ns)
  {
    const std::uint64_t d = duration_ns > 0 ? static_cast<std::uint64_t>(duration_ns) : 0U;
    ++count_;
    sum_ns_ += d;
    min_ns_ = d < min_ns_ ? d : min_ns_;
    max_ns_ = d > max_ns_ ? d : max_ns_;
    ++histogram_[static_cast<std::size_t>(bucket_of(d))];
  }

  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] std::int64_t min_ns() const { return count_ == 0 ? 0 : static_cast<std::int64_t>(min_ns_); }
  [[nodiscard]] std::int64_t max_ns() const { return static_cast<std::int64_t>(max_ns_); }
  [[nodiscard]] double mean_ns() const
  {
    return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_) / static_cast<double>(count_);
  }
  [[nodiscard]] std::int64_t median_ns() const { return percentile_ns(0.5); }
  [[nodiscard]] std::int64_t p99_ns() const { return percentile_ns(0.99); }

  // Smallest bucket upper edge below which at least fraction p of the samples lie, clamped to
  // [min, max] so that a single sample reports itself exactly.
  [[nodiscard]] std::int64_t percentile_ns(double p) const
  {
    if (count_ == 0) {
      return 0;
    }
    const double wanted = p * static_cast<double>(count_);
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
      seen += histogram_[static_cast<std::size_t>(b)];
      if (static_cast<double>(seen) >= wanted && seen > 0) {
        std::uint64_t edge = upper_edge(b);
        edge = edge < min_ns_ ? min_ns_ : edge;
        edge = edge > max_ns_ ? max_ns_ : edge;
        return static_cast<std::int64_t>(edge);
      }
    }
    return max_ns();
  }

  [[nodiscard]] const std::array<Counter, kBuckets>& histogram() const { return histogram_; }

  // Bucket b holds durations in [lower_edge(b), upper_edge(b)].
  static constexpr int bucket_of(std::uint64_t d)
  {
    if (d < kSubBuckets) {
      return static_cast<int>(d);
    }
    if (std::bit_width(d) > kMaxExponent) {
      return kBuckets - 1;
    }
    const int exponent = std::bit_width(d) - 5;  // d >> exponent has 5 bits: 16..31
    return (exponent + 1) * kSubBuckets + static_cast<int>((d >> exponent) - kSubBuckets);
  }
  static constexpr std::uint64_t lower_edge(int b)
  {
    if (b < kSubBuckets) {
      return static_cast<std::uint64_t>(b);
    }
    const int exponent = b / kSubBuckets - 1;
    return static_cast<std::uint64_t>(kSubBuckets + b % kSubBuckets) << exponent;
  }
  static constexpr std::uint64_t upper_edge(int b)
  {
    return b + 1 < kBuckets ? lower_edge(b + 1) - 1 : std::numeric_limits<std::uint64_t>::max();
  }

private:
  std::uint64_t count_ = 0;
  std::uint64_t sum_ns_ = 0;
  std::uint64_t min_ns_ = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t max_ns_ = 0;
  std::array<Counter, kBuckets> histogram_{};
};

}  // namespace pkc::firmware
