#pragma once
// The run report of pkc-demo: per method, the scenario's figures (manipulability, tracking),
// what the runtime did (plans, fallbacks, deadline misses, overruns) and the per-task
// execution-time statistics of this machine (min / median / p99 / max and the histogram), with
// the machine named. Markdown for people, JSON for scripts. Host code.

#include "firmware/executive/execution_stats.hpp"
#include "firmware/tools/panda_session.hpp"

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace pkc::tools {

struct RunReport {
  std::string title;
  std::string scenario;  // one line: what was run
  std::string machine;   // host name and hardware, see machine_name()
  std::vector<SessionResult> runs;
};

// "host: <hostname>; <CPU, logical CPUs, kernel, compiler>".
[[nodiscard]] std::string machine_name();

// One histogram row: the samples in [lower_ns, upper_ns].
struct HistogramBin {
  std::int64_t lower_ns = 0;
  std::int64_t upper_ns = 0;
  std::uint64_t count = 0;
};

// The execution-time histogram regrouped into octaves ([2^k, 2^(k+1)) ns), empty octaves left out
// at both ends; the counts add up to stats.count().
[[nodiscard]] std::vector<HistogramBin> octave_histogram(const firmware::ExecutionStats& stats);

void write_markdown(const RunReport& report, std::ostream& out);
void write_json(const RunReport& report, std::ostream& out);

// JSON if the name ends in ".json", else markdown. False with a message if the file fails.
bool write_run_report(const RunReport& report, const std::filesystem::path& path, std::string& error);

}  // namespace pkc::tools
