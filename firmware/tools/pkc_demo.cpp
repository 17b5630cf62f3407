// Loopback-simulation demo for the Panda: the panda-manipulability scenario
// (shared/spec/scenarios.md) for 6 s on the deterministic executive, with the servo talking
// CiA 402 over two simulated CAN FD buses to seven simulated drives (hal/sim), once each with
// RMRC, servo-side ASC (k = 50), the MPC running the ASC planner, the MPC running the PKC and the
// MPC running the PKC in nullspace coordinates.
// Prints one row per run: manipulability, task tracking error (from the measured joint
// positions), fallbacks, deadline misses and the servo/MPC execution-time statistics of this
// machine. --report writes them (with histograms) to a file, --record the CAN traffic.

#include "firmware/executive/schedule.hpp"
#include "firmware/tools/panda_session.hpp"
#include "firmware/tools/run_report.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace {

using namespace pkc::tools;

constexpr const char* kUsage =
    "usage: pkc-demo [--method rmrc|asc|asc-planner|pkc|pkc-nullspace]... [--duration SECONDS] [--report FILE]\n"
    "                [--record DIR]\n"
    "\n"
    "Runs the panda-manipulability scenario over the CiA 402 loopback (2 CAN FD buses, 7 drives) on the\n"
    "deterministic executive, once per method (default: all five), and prints one row per method.\n"
    "  --method M        run only M (repeatable): rmrc, asc (servo-side ASC k = 50), asc-planner (MPC with\n"
    "                    the ASC planner), pkc (MPC with the PKC), pkc-nullspace (the PKC in nullspace\n"
    "                    coordinates: one variable per node)\n"
    "  --duration S      seconds of the scenario after the drives are up (default 6)\n"
    "  --report FILE     write the run report: JSON if FILE ends in .json, else markdown\n"
    "  --record DIR      write one candump -l log per bus and method: DIR/<method>-can0.log, DIR/<method>-can1.log\n"
    "                    (replay them with pkc-replay --method <method> DIR/<method>-can*.log)\n";

constexpr double kServoPeriodS = static_cast<double>(pkc::firmware::default_schedule().minor_frame_ns) * 1e-9;

struct Options {
  std::vector<Method> methods;
  double duration_s = 6.0;
  std::string report;
  std::string record;
};

bool parse(int argc, char** argv, Options& o)
{
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (arg == "--method" && has_value) {
      const auto m = parse_method(argv[++i]);
      if (!m) {
        std::fprintf(stderr, "pkc-demo: unknown method '%s'\n", argv[i]);
        return false;
      }
      o.methods.push_back(*m);
    } else if (arg == "--duration" && has_value) {
      char* end = nullptr;
      o.duration_s = std::strtod(argv[++i], &end);
      // At least one servo tick: a shorter duration rounds to zero ticks and would run nothing.
      if (end == argv[i] || *end != '\0' || !(o.duration_s >= kServoPeriodS) || o.duration_s > 3600.0) {
        std::fprintf(stderr, "pkc-demo: --duration needs seconds in [%g, 3600] (at least one servo period), got '%s'\n",
                     kServoPeriodS, argv[i]);
        return false;
      }
    } else if (arg == "--report" && has_value) {
      o.report = argv[++i];
    } else if (arg == "--record" && has_value) {
      o.record = argv[++i];
    } else {
      std::fprintf(stderr, "pkc-demo: unexpected argument '%s'\n", argv[i]);
      return false;
    }
  }
  if (o.methods.empty()) {
    o.methods.assign(std::begin(kAllMethods), std::end(kAllMethods));
  }
  return true;
}

double us(std::int64_t ns) { return static_cast<double>(ns) * 1e-3; }

}  // namespace

int main(int argc, char** argv)
{
  Options options;
  if (!parse(argc, argv, options)) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const auto duration_ns = static_cast<std::int64_t>(options.duration_s * 1e9 + 0.5);
  std::printf("pkc-demo: panda-manipulability, %.2f s, 1 kHz servo over CiA 402 loopback (2 CAN FD buses, 7 drives),\n"
              "MPC period 100 ms, ASC planner 16-node plans (T = 1.5 s), PKC 15-node plans (T_PKC = 1.4 s),\n"
              "deterministic executive (virtual clock)\n\n",
              options.duration_s);
  RunReport report;
  report.title = "pkc-demo run report";
  std::array<char, 32> duration{};
  std::snprintf(duration.data(), duration.size(), "%.3g", options.duration_s);
  report.scenario = std::string("panda-manipulability (shared/spec/scenarios.md), ") + duration.data() +
                    " s after bring-up, 1 kHz servo over the CiA 402 loopback (2 CAN FD buses, 7 drives), "
                    "MPC period 100 ms, deterministic executive";
  report.machine = machine_name();
  bool failed = false;
  for (const Method method : options.methods) {
    LoopbackBackend backend;
    std::string error;
    if (!options.record.empty() && !backend.record_to(options.record, std::string(method_option(method)) + "-", error)) {
      std::fprintf(stderr, "pkc-demo: %s\n", error.c_str());
      return 1;
    }
    SessionResult r = run_session(method, backend, duration_ns);
    if (!r.came_up) {
      std::fprintf(stderr, "%s: drives did not come up\n", method_label(method));
    }
    if (!options.record.empty() && backend.record_failures() != 0) {
      std::fprintf(stderr, "pkc-demo: %u frames of %s could not be logged\n", backend.record_failures(), method_label(method));
      failed = true;
    }
    failed = failed || !r.came_up || !r.stop_reason.empty();
    report.runs.push_back(std::move(r));
  }
  std::printf("%-19s %7s %8s %7s %6s %10s %6s %6s %6s %5s | %-24s | %-24s\n", "method", "m0", "m_min", "% m0", "t[s]",
              "track[mm]", "plans", "fb_pl", "fb_asc", "miss", "servo us med/p99/max", "MPC cycle us med/p99/max");
  for (const SessionResult& r : report.runs) {
    std::printf("%-19s %7.4f %8.4f %6.1f%% %6.2f %10.3f %6u %6u %6u %5u | %7.1f %7.1f %8.1f | %7.0f %7.0f %8.0f%s%s\n",
                method_label(r.method), r.m0, r.m_min, r.m0 > 0.0 ? 100.0 * r.m_min / r.m0 : 0.0, r.t_m_min,
                1e3 * r.max_tracking_error, r.plans, r.previous_plan_fallbacks, r.asc_fallbacks, r.deadline_misses,
                us(r.stats.servo.median_ns()), us(r.stats.servo.p99_ns()), us(r.stats.servo.max_ns()),
                us(r.stats.mpc_cycle.median_ns()), us(r.stats.mpc_cycle.p99_ns()), us(r.stats.mpc_cycle.max_ns()),
                r.stop_reason.empty() ? "" : "  STOPPED: ", r.stop_reason.c_str());
  }
  std::printf("\nspec reference (RMRC, ideal joints): m0 = 0.0802, minimum 22.8 %% at t = 3.97 s; ASC k = 50: 40.9 %%;\n"
              "PKC (independent implementation, benchmarks.md B3): 55.9 %%.\n"
              "servo time includes the CAN loopback simulation of the read; medians/p99 from a log-linear\n"
              "histogram (within 6.25 %%). fb_pl: frames run on the previous plan; fb_asc: switches to ASC.\n"
              "machine: %s\n",
              report.machine.c_str());
  if (!options.report.empty()) {
    std::string error;
    if (!write_run_report(report, options.report, error)) {
      std::fprintf(stderr, "pkc-demo: %s\n", error.c_str());
      return 1;
    }
    std::printf("report: %s\n", options.report.c_str());
  }
  if (!options.record.empty()) {
    std::printf("CAN logs: %s/<method>-can0.log, <method>-can1.log\n", options.record.c_str());
  }
  return failed ? 1 : 0;
}
