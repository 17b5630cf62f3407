#pragma once
// The benchmark definitions of shared/spec/benchmarks.md, each a function that runs it, prints its
// markdown tables and writes its CSV files and SVG figures into the output folder.

#include <string>
#include <vector>

namespace pkc::bench {

struct BenchOptions {
  std::string output_dir = "bench-results";
  std::vector<int> b1_seeds;           // trajectory indices 0..49 of B1
  std::vector<std::string> methods;    // empty: all
  int repeat = 3;                      // closed-loop repetitions for timing distributions
  bool quick = false;
  [[nodiscard]] bool wants(const std::string& method) const;
};

class OutputFiles;

// Each writes its CSV and SVG files through `files` and returns the markdown it printed
// (collected into the summary file).
std::string run_b1_random_trajectories(const BenchOptions& options, OutputFiles& files);
std::string run_b2_obstacle_gradients(const BenchOptions& options, OutputFiles& files);
std::string run_b3_manipulability(const BenchOptions& options, OutputFiles& files);
std::string run_b4_smoothness(const BenchOptions& options, OutputFiles& files);

// A single-line progress indicator on stderr ("B3 PKC shifted: cycle 12/60").
void progress(const std::string& text);
void progress_done();

}  // namespace pkc::bench
