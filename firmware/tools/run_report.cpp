#include "firmware/tools/run_report.hpp"

#include "firmware/tools/bench/machine.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <array>
#include <bit>
#include <cstdio>
#include <fstream>

namespace pkc::tools {
namespace {

struct TaskRow {
  const char* name;
  const char* what;
  const firmware::ExecutionStats* stats;
};

std::array<TaskRow, 3> task_rows(const SessionResult& run)
{
  return {TaskRow{"servo", "per 1 ms tick, CAN loopback or replay of the read included", &run.stats.servo},
          TaskRow{"mpc_slice", "per minor frame's MPC slice", &run.stats.mpc_slice},
          TaskRow{"mpc_cycle", "per MPC job, release to completion", &run.stats.mpc_cycle}};
}

std::string us(std::int64_t ns)
{
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.1f", static_cast<double>(ns) * 1e-3);
  return text.data();
}

std::string fixed(double value, int digits)
{
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.*f", digits, value);
  return text.data();
}

nlohmann::json timing_json(const firmware::ExecutionStats& s)
{
  nlohmann::json j;
  j["count"] = s.count();
  j["min_ns"] = s.min_ns();
  j["median_ns"] = s.median_ns();
  j["p99_ns"] = s.p99_ns();
  j["max_ns"] = s.max_ns();
  j["mean_ns"] = s.mean_ns();
  nlohmann::json bins = nlohmann::json::array();
  for (const HistogramBin& b : octave_histogram(s)) {
    bins.push_back({{"lower_ns", b.lower_ns}, {"upper_ns", b.upper_ns}, {"count", b.count}});
  }
  j["histogram"] = bins;
  return j;
}

}  // namespace

std::string machine_name()
{
  std::array<char, 256> host{};
  if (gethostname(host.data(), host.size() - 1) != 0) {
    host[0] = '\0';
  }
  return std::string("host ") + (host[0] != '\0' ? host.data() : "unknown") + "; " + bench::machine_description();
}

std::vector<HistogramBin> octave_histogram(const firmware::ExecutionStats& stats)
{
  // Octave i holds [2^(i-1), 2^i - 1] ns (octave 0: exactly 0 ns); the last one, which holds the
  // histogram's open-ended top bucket, reaches to the largest duration.
  using Stats = firmware::ExecutionStats;
  constexpr std::size_t kOctaves = static_cast<std::size_t>(std::bit_width(Stats::lower_edge(Stats::kBuckets - 1))) + 1;
  std::array<std::uint64_t, kOctaves> octaves{};
  const auto& h = stats.histogram();
  for (int b = 0; b < Stats::kBuckets; ++b) {
    octaves[static_cast<std::size_t>(std::bit_width(Stats::lower_edge(b)))] +=
        h[static_cast<std::size_t>(b)];
  }
  std::size_t first = 0;
  std::size_t last = octaves.size();
  while (first < octaves.size() && octaves[first] == 0) {
    ++first;
  }
  while (last > first && octaves[last - 1] == 0) {
    --last;
  }
  std::vector<HistogramBin> bins;
  for (std::size_t i = first; i < last; ++i) {
    const std::int64_t lower = i == 0 ? 0 : std::int64_t{1} << (i - 1);
    const std::int64_t upper =
        i == 0 ? 0 : (i + 1 == kOctaves ? std::numeric_limits<std::int64_t>::max() : (std::int64_t{1} << i) - 1);
    bins.push_back(HistogramBin{lower, upper, octaves[i]});
  }
  return bins;
}

void write_markdown(const RunReport& report, std::ostream& out)
{
  out << "# " << report.title << "\n\n";
  out << report.scenario << "\n\n";
  out << "Machine: " << report.machine << "\n\n";
  out << "Execution times are wall-clock on this machine; the executive's clock is virtual, so they do not\n"
         "change the run. Median and p99 come from a log-linear histogram (within 6.25 %).\n\n";
  out << "| method | m0 | m_min | % of m0 | t(m_min) [s] | track [mm] | plans | fallback prev. plan | fallback ASC | "
         "deadline misses | MPC failures | servo overruns | stop |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SessionResult& r : report.runs) {
    out << "| " << method_label(r.method) << " | " << fixed(r.m0, 4) << " | " << fixed(r.m_min, 4) << " | "
        << fixed(r.m0 > 0.0 ? 100.0 * r.m_min / r.m0 : 0.0, 1) << " | " << fixed(r.t_m_min, 2) << " | "
        << fixed(1e3 * r.max_tracking_error, 3) << " | " << r.plans << " | " << r.previous_plan_fallbacks << " | "
        << r.asc_fallbacks << " | " << r.deadline_misses << " | " << r.mpc_failures << " | "
        << r.stats.servo_overruns.total() << " | " << (r.came_up ? (r.stop_reason.empty() ? "none" : r.stop_reason) : "drives did not come up")
        << " |\n";
  }
  for (const SessionResult& r : report.runs) {
    out << "\n## " << method_label(r.method) << "\n\n";
    out << "Servo ticks: " << r.frames << ", MPC work units: " << r.stats.mpc_work_units << ".\n\n";
    out << "| task | samples | min [us] | median [us] | p99 [us] | max [us] |\n|---|---|---|---|---|---|\n";
    for (const TaskRow& t : task_rows(r)) {
      if (t.stats->count() == 0) {
        continue;
      }
      out << "| " << t.name << " (" << t.what << ") | " << t.stats->count() << " | " << us(t.stats->min_ns()) << " | "
          << us(t.stats->median_ns()) << " | " << us(t.stats->p99_ns()) << " | " << us(t.stats->max_ns()) << " |\n";
    }
    for (const TaskRow& t : task_rows(r)) {
      if (t.stats->count() == 0) {
        continue;
      }
      out << "\n" << t.name << " histogram:\n\n```\n";
      const std::vector<HistogramBin> bins = octave_histogram(*t.stats);
      std::uint64_t peak = 1;
      for (const HistogramBin& b : bins) {
        peak = std::max(peak, b.count);
      }
      for (const HistogramBin& b : bins) {
        std::array<char, 64> range{};
        std::snprintf(range.data(), range.size(), "%10s .. %10s us %8llu ", us(b.lower_ns).c_str(),
                      us(b.upper_ns).c_str(), static_cast<unsigned long long>(b.count));
        out << range.data() << std::string(static_cast<std::size_t>(40 * b.count / peak), '#') << "\n";
      }
      out << "```\n";
    }
  }
}

void write_json(const RunReport& report, std::ostream& out)
{
  nlohmann::json j;
  j["title"] = report.title;
  j["scenario"] = report.scenario;
  j["machine"] = report.machine;
  j["runs"] = nlohmann::json::array();
  for (const SessionResult& r : report.runs) {
    nlohmann::json run;
    run["method"] = method_option(r.method);
    run["came_up"] = r.came_up;
    run["servo_ticks"] = r.frames;
    run["m0"] = r.m0;
    run["m_min"] = r.m_min;
    run["m_min_fraction_of_m0"] = r.m0 > 0.0 ? r.m_min / r.m0 : 0.0;
    run["t_m_min_s"] = r.t_m_min;
    run["max_tracking_error_m"] = r.max_tracking_error;
    run["plans"] = r.plans;
    run["fallbacks_previous_plan"] = r.previous_plan_fallbacks;
    run["fallbacks_asc"] = r.asc_fallbacks;
    run["deadline_misses"] = r.deadline_misses;
    run["mpc_failures"] = r.mpc_failures;
    run["servo_overruns"] = r.stats.servo_overruns.total();
    run["mpc_work_units"] = r.stats.mpc_work_units;
    run["stop_reason"] = r.stop_reason;
    nlohmann::json timing;
    for (const TaskRow& t : task_rows(r)) {
      timing[t.name] = timing_json(*t.stats);
    }
    run["execution_time"] = timing;
    j["runs"].push_back(run);
  }
  out << j.dump(2) << "\n";
}

bool write_run_report(const RunReport& report, const std::filesystem::path& path, std::string& error)
{
  std::ofstream out(path);
  if (!out) {
    error = path.string() + ": cannot be written";
    return false;
  }
  if (path.extension() == ".json") {
    write_json(report, out);
  } else {
    write_markdown(report, out);
  }
  out.flush();
  if (!out) {
    error = path.string() + ": write failed";
    return false;
  }
  return true;
}

}  // namespace pkc::tools
