// pkc-replay: re-runs the controller on the deterministic executive against recorded CAN
// traffic (one candump -l log per bus, as pkc-demo --record writes them) and compares every frame
// the master sends now with the frame it sent then. The drives' recorded frames (TPDOs,
// heartbeats, EMCY, SDO answers) are fed back at their recorded times under a virtual clock.
// Exit status: 0 no difference, 1 a difference, 2 bad usage or a log that cannot be replayed
// (unreadable, no method in its name, not the Panda's buses).

#include "firmware/tools/panda_session.hpp"
#include "hal/canopen/panda_network.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace {

using namespace pkc::tools;

constexpr const char* kUsage =
    "usage: pkc-replay [--method rmrc|asc|asc-planner|pkc|pkc-nullspace] LOG...\n"
    "\n"
    "Replays candump -l logs of a Panda session (both buses: can0 and can1, in one file or one per bus) and\n"
    "compares every frame the master sends with the recorded one. The method must be the one recorded;\n"
    "without --method it is taken from the log names, <method>-<bus>.log (pkc-demo --record) or <method>.log.\n"
    "Prints 'no difference over N frames' or the first difference (time, bus, expected and sent frame).\n"
    "Exit status: 0 no difference, 1 a difference, 2 bad usage or a log that cannot be replayed (unreadable,\n"
    "no method in its name and no --method, interfaces other than can0 and can1).\n";

// "rmrc, asc, ...": every method as --method takes it.
std::string method_options()
{
  std::string out;
  for (const Method m : kAllMethods) {
    out += (out.empty() ? "" : ", ") + std::string(method_option(m));
  }
  return out;
}

// The method a log name starts with, followed by '-' or '.': "asc-planner-can0.log" and
// "asc-planner.log" are asc-planner, not asc (the longest method name that fits wins).
std::optional<Method> method_from_file_name(const std::filesystem::path& path)
{
  const std::string name = path.filename().string();
  std::optional<Method> found;
  std::size_t found_length = 0;
  for (const Method m : kAllMethods) {
    const std::string_view option = method_option(m);
    if (name.size() > option.size() && name.starts_with(option) && (name[option.size()] == '-' || name[option.size()] == '.') &&
        option.size() > found_length) {
      found = m;
      found_length = option.size();
    }
  }
  return found;
}

// Every log names the same method; else a message for the user.
std::optional<Method> method_from_file_names(const std::vector<std::filesystem::path>& logs, std::string& error)
{
  std::optional<Method> method;
  for (const std::filesystem::path& log : logs) {
    const std::optional<Method> m = method_from_file_name(log);
    if (!m) {
      error = "cannot tell the method from the log name '" + log.filename().string() +
              "' (<method>-<bus>.log or <method>.log, method one of " + method_options() + "); "
              "give it with --method";
      return std::nullopt;
    }
    if (method && *m != *method) {
      error = std::string("the log names give two methods, ") + method_option(*method) + " and " + method_option(*m) +
              "; give the recorded one with --method";
      return std::nullopt;
    }
    method = m;
  }
  return method;
}

// The interfaces in the log that are not one of the Panda's buses, or a bus the log lacks:
// either way the drives could not come up, which is the input's fault, not a difference.
bool has_the_panda_buses(const std::vector<pkc::hal::CandumpRecord>& log, std::string& error)
{
  std::set<std::string> found;
  for (const pkc::hal::CandumpRecord& r : log) {
    found.insert(r.interface);
  }
  std::set<std::string> panda;
  for (const pkc::hal::canopen::BusConfig& bus : pkc::hal::canopen::kPandaBuses) {
    panda.insert(bus.name);
  }
  if (found == panda) {
    return true;
  }
  auto listed = [](const std::set<std::string>& names) {
    std::string out;
    for (const std::string& name : names) {
      out += (out.empty() ? "" : ", ") + name;
    }
    return out;
  };
  error = "the logs hold the interfaces " + listed(found) + "; a Panda replay needs exactly " + listed(panda) +
          " (rename the interfaces in the log)";
  return false;
}

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

int main(int argc, char** argv)
{
  std::optional<Method> method;
  std::vector<std::filesystem::path> logs;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (arg == "--method") {
      method = i + 1 < argc ? parse_method(argv[++i]) : std::nullopt;
      if (!method) {
        std::fprintf(stderr, "pkc-replay: --method needs one of %s\n%s", method_options().c_str(), kUsage);
        return 2;
      }
    } else if (arg.starts_with("-")) {
      std::fprintf(stderr, "pkc-replay: unknown option '%s'\n%s", argv[i], kUsage);
      return 2;
    } else {
      logs.emplace_back(arg);
    }
  }
  if (logs.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  std::string error;
  if (!method) {
    method = method_from_file_names(logs, error);
    if (!method) {
      std::fprintf(stderr, "pkc-replay: %s\n", error.c_str());
      return 2;
    }
  }
  std::vector<pkc::hal::CandumpRecord> log;
  std::uint64_t dropped = 0;
  if (!read_logs(logs, log, error, &dropped)) {
    std::fprintf(stderr, "pkc-replay: %s\n", error.c_str());
    return 2;
  }
  if (dropped > 0) {
    std::fprintf(stderr,
                 "pkc-replay: note: candump reported %llu dropped frame(s) in these logs; a difference where they were "
                 "lost is the capture's, not the controller's\n",
                 static_cast<unsigned long long>(dropped));
  }
  if (log.empty()) {
    std::fprintf(stderr, "pkc-replay: the logs hold no frames\n");
    return 2;
  }
  if (!has_the_panda_buses(log, error)) {
    std::fprintf(stderr, "pkc-replay: %s\n", error.c_str());
    return 2;
  }
  const ReplayResult r = replay_session(*method, log);
  // Times are printed on the log's clock, so they can be looked up in the log.
  std::printf("pkc-replay: %s, %zu records from %zu log(s), log time %.6f s onwards; ", method_label(*method),
              log.size(), logs.size(), seconds(r.log_origin_ns));
  if (r.session.came_up) {
    std::printf("drives up at log time %.6f s; ", seconds(r.log_origin_ns + r.session.ready_ns));
  } else {
    std::printf("drives did not come up; ");
  }
  std::printf("%lld servo ticks replayed; %zu recorded frames fed to the master\n",
              static_cast<long long>(r.session.frames), r.frames_received);
  if (!r.first_difference) {
    std::printf("no difference over %zu frames\n", r.frames_sent);
    return 0;
  }
  const ReplayDifference& d = *r.first_difference;
  std::printf("first difference at log time %.6f s, bus %s, frame %zu sent on that bus (0-based):\n", seconds(d.t_ns),
              d.bus.c_str(), d.sent_index);
  if (d.expected) {
    std::printf("  expected: %s   (recorded at %.6f s)\n", describe_frame(d.bus, d.expected->frame).c_str(),
                seconds(d.expected->timestamp_ns));
  } else {
    std::printf("  expected: nothing (the log has no more frames sent on %s)\n", d.bus.c_str());
  }
  if (d.actual) {
    std::printf("  got:      %s\n", describe_frame(d.bus, *d.actual).c_str());
  } else {
    std::printf("  got:      nothing (the replay ended without sending it)\n");
  }
  return 1;
}
