// pkc-bench: reproduces the seed's benchmark (Tables I and II, Figs. 2e, 3, 4, 5e) on the
// definitions of shared/spec/benchmarks.md, printing markdown tables and writing CSV and SVG files.

#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/elapsed.hpp"
#include "firmware/tools/bench/machine.hpp"
#include "firmware/tools/bench/report.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace {

const std::vector<std::string> kBenchmarks = {"B1", "B2", "B3", "B4"};
const std::vector<std::string> kMethods = {"shooting", "collocation", "indirect", "slsqp"};
constexpr int kSeedCount = 50;       // B1 trajectories 0..49
constexpr int kMaxRepeat = 1000;     // far beyond any useful run; keeps the count an int

void print_help()
{
  std::cout << R"(usage: pkc-bench [options]

Runs the PKC benchmarks of shared/spec/benchmarks.md and prints seed-style markdown tables.

  --bench LIST     benchmarks to run, comma separated: B1,B2,B3,B4 (default: all)
  --methods LIST   restrict methods: shooting,collocation,indirect,slsqp (default: all)
  --seeds LIST     B1 trajectory indices (0..49), items N or A-B (A <= B), comma separated,
                   e.g. 0-49, 0-9 or 3,7,10-12 (default: 0-49)
  --repeat N       repetitions of timed runs, 1..1000: B1 and B2 solves, B3 closed loops (default 3)
  --quick          a smaller run for smoke testing: B1 seeds 0-4 and repeat 1, unless --seeds
                   or --repeat is given (explicit options win, in any order)
  --out DIR        output folder for CSV, SVG and summary.md (default: bench-results)
  --help           this text

Every timing is wall time on one core; comparisons are measured side by side in the same run.
Exit status: 0 all results written, 1 a file could not be written, 2 bad arguments.
)";
}

// Comma-separated items; false for an empty list or an empty item ("B1,,B2", "B1,").
bool split(const std::string& s, std::vector<std::string>& items)
{
  items.clear();
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = s.find(',', from);
    items.push_back(s.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (items.back().empty()) {
      return false;
    }
    if (comma == std::string::npos) {
      return true;
    }
    from = comma + 1;
  }
}

// The whole of `text` as a decimal integer without sign, else false.
bool parse_count(std::string_view text, int& value)
{
  if (text.empty() || text.front() < '0' || text.front() > '9') {
    return false;
  }
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc{} && end == text.data() + text.size();
}

// Items "N" or "A-B" with A <= B, each index 0..49, checked before a range is expanded.
bool parse_seeds(const std::string& s, std::vector<int>& seeds)
{
  std::vector<std::string> items;
  if (!split(s, items)) {
    return false;
  }
  std::vector<int> out;
  for (const std::string& item : items) {
    const std::size_t dash = item.find('-');
    int a = 0;
    int b = 0;
    if (dash == std::string::npos) {
      if (!parse_count(item, a)) {
        return false;
      }
      b = a;
    } else if (!parse_count(std::string_view(item).substr(0, dash), a) ||
               !parse_count(std::string_view(item).substr(dash + 1), b)) {
      return false;
    }
    if (a > b || b >= kSeedCount) {
      return false;
    }
    for (int i = a; i <= b; ++i) {
      out.push_back(i);
    }
  }
  seeds = std::move(out);
  return true;
}

// Every item one of `known`; else names the first that is not.
bool parse_names(const std::string& s, const std::vector<std::string>& known, std::vector<std::string>& names,
                 std::string& unknown)
{
  if (!split(s, names)) {
    unknown = "'" + s + "'";
    return false;
  }
  for (const std::string& name : names) {
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      unknown = name;
      return false;
    }
  }
  return true;
}

std::string joined(const std::vector<std::string>& names)
{
  std::string out;
  for (const std::string& name : names) {
    out += (out.empty() ? "" : ", ") + name;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv)
{
  pkc::bench::BenchOptions options;
  std::vector<std::string> benches = kBenchmarks;
  bool seeds_given = false;
  bool repeat_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    // An option's value never starts with "--": "--out --quick" lacks the folder, it does not name it.
    auto value = [&]() -> std::string {
      if (i + 1 >= argc || std::string_view(argv[i + 1]).starts_with("--")) {
        std::cerr << "pkc-bench: " << arg << " needs a value (see --help)\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      print_help();
      return 0;
    } else if (arg == "--bench") {
      std::string unknown;
      if (!parse_names(value(), kBenchmarks, benches, unknown)) {
        std::cerr << "pkc-bench: unknown benchmark " << unknown << " (" << joined(kBenchmarks) << ")\n";
        return 2;
      }
    } else if (arg == "--methods") {
      std::string unknown;
      if (!parse_names(value(), kMethods, options.methods, unknown)) {
        std::cerr << "pkc-bench: unknown method " << unknown << " (" << joined(kMethods) << ")\n";
        return 2;
      }
    } else if (arg == "--seeds") {
      const std::string seeds = value();
      if (!parse_seeds(seeds, options.b1_seeds)) {
        std::cerr << "pkc-bench: --seeds takes indices 0..49 as N or A-B with A <= B, comma separated, e.g. 0-9 or "
                     "1,4,7; got '"
                  << seeds << "'\n";
        return 2;
      }
      seeds_given = true;
    } else if (arg == "--repeat") {
      const std::string repeat = value();
      if (!parse_count(repeat, options.repeat) || options.repeat < 1 || options.repeat > kMaxRepeat) {
        std::cerr << "pkc-bench: --repeat takes a whole number 1.." << kMaxRepeat << ", got '" << repeat << "'\n";
        return 2;
      }
      repeat_given = true;
    } else if (arg == "--quick") {
      options.quick = true;
    } else if (arg == "--out") {
      options.output_dir = value();
    } else {
      std::cerr << "pkc-bench: unknown option " << arg << " (see --help)\n";
      return 2;
    }
  }
  if (!seeds_given) {
    parse_seeds(options.quick ? "0-4" : "0-49", options.b1_seeds);
  }
  if (!repeat_given && options.quick) {
    options.repeat = 1;
  }
  const std::vector<std::pair<std::string, std::function<std::string(const pkc::bench::BenchOptions&,
                                                                     pkc::bench::OutputFiles&)>>>
      all = {
          {"B1", pkc::bench::run_b1_random_trajectories},
          {"B2", pkc::bench::run_b2_obstacle_gradients},
          {"B3", pkc::bench::run_b3_manipulability},
          {"B4", pkc::bench::run_b4_smoothness},
      };
  std::error_code ec;
  std::filesystem::create_directories(options.output_dir, ec);
  if (ec) {
    std::cerr << "pkc-bench: cannot create " << options.output_dir << ": " << ec.message() << "\n";
    return 1;
  }
  pkc::bench::OutputFiles files(options.output_dir);
  // Checked before any runs: an unwritable folder should not cost the minutes of the benchmarks.
  if (!files.text("summary.md", "")) {
    std::cerr << "pkc-bench: cannot write " << options.output_dir << "/summary.md\n";
    return 1;
  }

  std::ostringstream summary;
  const std::string machine = pkc::bench::machine_description();
  summary << "# pkc-bench results\n\nMachine: " << machine << "\n\n";
  std::cout << "Machine: " << machine << "\n\n";
  for (const auto& name : benches) {
    for (const auto& [id, run] : all) {
      if (id == name) {
        const auto t0 = pkc::bench::BenchClock::now();
        summary << run(options, files);
        const double s = pkc::bench::seconds_since(t0);
        std::cerr << name << " took " << s << " s\n";
      }
    }
  }
  files.text("summary.md", summary.str());
  if (!files.unwritten().empty()) {
    for (const std::string& file : files.unwritten()) {
      std::cerr << "pkc-bench: cannot write " << file << "\n";
    }
    return 1;
  }
  std::cout << "Results written to " << options.output_dir << "/\n";
  return 0;
}

namespace pkc::bench {

bool BenchOptions::wants(const std::string& method) const
{
  if (methods.empty()) {
    return true;
  }
  for (const auto& m : methods) {
    if (m == method) {
      return true;
    }
  }
  return false;
}

// The line is rewritten in place with terminal escapes, which a log file would keep as noise.
void progress(const std::string& text)
{
  if (isatty(fileno(stderr)) == 0) {
    return;
  }
  std::fprintf(stderr, "\r\033[K%s", text.c_str());
  std::fflush(stderr);
}

void progress_done()
{
  if (isatty(fileno(stderr)) == 0) {
    return;
  }
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

}  // namespace pkc::bench
