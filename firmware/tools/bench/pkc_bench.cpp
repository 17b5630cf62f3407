// pkc-bench: reproduces the seed's benchmark (Tables I and II, Figs. 2e, 3, 4, 5e) on the
// definitions of shared/spec/benchmarks.md, printing markdown tables and writing CSV and SVG files.

#include "firmware/tools/bench/benchmarks.hpp"
#include "firmware/tools/bench/machine.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

void print_help()
{
  std::cout << R"(usage: pkc-bench [options]

Runs the PKC benchmarks of shared/spec/benchmarks.md and prints seed-style markdown tables.

  --bench LIST     benchmarks to run, comma separated: B1,B2,B3,B4 (default: all)
  --methods LIST   restrict methods: shooting,collocation,indirect,slsqp (default: all)
  --seeds A-B      B1 trajectory indices (0..49), e.g. 0-49, 0-9 or 3,7 (default: 0-49)
  --repeat N       repetitions of timed runs: B2 solves, B3 closed loops (default 3)
  --quick          a smaller run for smoke testing (B1 seeds 0-4, repeat 1)
  --out DIR        output folder for CSV, SVG and summary.md (default: bench-results)
  --help           this text

Every timing is wall time on one core; comparisons are measured side by side in the same run.
)";
}

std::vector<std::string> split(const std::string& s)
{
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) {
      out.push_back(item);
    }
  }
  return out;
}

bool parse_seeds(const std::string& s, std::vector<int>& seeds)
{
  seeds.clear();
  for (const auto& part : split(s)) {
    const auto dash = part.find('-');
    try {
      if (dash == std::string::npos) {
        seeds.push_back(std::stoi(part));
      } else {
        const int a = std::stoi(part.substr(0, dash));
        const int b = std::stoi(part.substr(dash + 1));
        for (int i = a; i <= b; ++i) {
          seeds.push_back(i);
        }
      }
    } catch (const std::exception&) {
      return false;
    }
  }
  for (int i : seeds) {
    if (i < 0 || i > 49) {
      return false;
    }
  }
  return !seeds.empty();
}

}  // namespace

int main(int argc, char** argv)
{
  pkc::bench::BenchOptions options;
  std::vector<std::string> benches = {"B1", "B2", "B3", "B4"};
  parse_seeds("0-49", options.b1_seeds);
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "pkc-bench: " << arg << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      print_help();
      return 0;
    } else if (arg == "--bench") {
      benches = split(value());
    } else if (arg == "--methods") {
      options.methods = split(value());
    } else if (arg == "--seeds") {
      if (!parse_seeds(value(), options.b1_seeds)) {
        std::cerr << "pkc-bench: --seeds takes indices 0..49, e.g. 0-9 or 1,4,7\n";
        return 2;
      }
    } else if (arg == "--repeat") {
      options.repeat = std::max(1, std::atoi(value().c_str()));
    } else if (arg == "--quick") {
      options.quick = true;
      parse_seeds("0-4", options.b1_seeds);
      options.repeat = 1;
    } else if (arg == "--out") {
      options.output_dir = value();
    } else {
      std::cerr << "pkc-bench: unknown option " << arg << " (see --help)\n";
      return 2;
    }
  }
  const std::vector<std::pair<std::string, std::function<std::string(const pkc::bench::BenchOptions&)>>> all = {
      {"B1", pkc::bench::run_b1_random_trajectories},
      {"B2", pkc::bench::run_b2_obstacle_gradients},
      {"B3", pkc::bench::run_b3_manipulability},
      {"B4", pkc::bench::run_b4_smoothness},
  };
  // Checked before any runs: a typo should not cost the minutes of the benchmarks before it.
  for (const auto& name : benches) {
    if (std::none_of(all.begin(), all.end(), [&](const auto& bench) { return bench.first == name; })) {
      std::cerr << "pkc-bench: unknown benchmark " << name << " (B1, B2, B3, B4)\n";
      return 2;
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(options.output_dir, ec);
  if (ec) {
    std::cerr << "pkc-bench: cannot create " << options.output_dir << ": " << ec.message() << "\n";
    return 1;
  }

  std::ostringstream summary;
  const std::string machine = pkc::bench::machine_description();
  summary << "# pkc-bench results\n\nMachine: " << machine << "\n\n";
  std::cout << "Machine: " << machine << "\n\n";
  for (const auto& name : benches) {
    for (const auto& [id, run] : all) {
      if (id == name) {
        const auto t0 = std::chrono::steady_clock::now();
        summary << run(options);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cerr << name << " took " << s << " s\n";
      }
    }
  }
  std::ofstream(options.output_dir + "/summary.md") << summary.str();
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

void progress(const std::string& text)
{
  std::fprintf(stderr, "\r\033[K%s", text.c_str());
  std::fflush(stderr);
}

void progress_done()
{
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

}  // namespace pkc::bench
