#pragma once
// Output of the benchmark tool: markdown tables for the terminal and docs, CSV for analysis,
// SVG line plots for the figures (cost over time, joint trajectories with limits shaded).

#include <string>
#include <utility>
#include <vector>

namespace pkc::bench {

class MarkdownTable {
public:
  explicit MarkdownTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void add_row(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  [[nodiscard]] std::string str() const;

private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

// Writes columns of equal length with a header line; returns false if the file cannot be written.
// With labels, every row starts with its label (a name without commas), and header[0] names
// that column.
bool write_csv(const std::string& path, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& columns, const std::vector<std::string>& labels = {});

struct PlotSeries {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
};

struct PlotBand {  // a shaded horizontal band, e.g. the region beyond a joint limit
  double y_low = 0.0;
  double y_high = 0.0;
};

struct Plot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotBand> bands;
  bool log_y = false;
  bool markers = false;  // a dot at every sample, for series of a few points (a parameter sweep)
};

bool write_svg(const std::string& path, const Plot& plot);

// The files the benchmarks write into the output folder. A file that cannot be written is
// remembered, so the tool can name it and fail instead of announcing results it did not write.
class OutputFiles {
public:
  explicit OutputFiles(std::string dir) : dir_(std::move(dir)) {}
  bool csv(const std::string& name, const std::vector<std::string>& header,
           const std::vector<std::vector<double>>& columns, const std::vector<std::string>& labels = {});
  bool svg(const std::string& name, const Plot& plot);
  bool text(const std::string& name, const std::string& content);
  // Paths of the files that could not be written, in the order they were tried.
  [[nodiscard]] const std::vector<std::string>& unwritten() const { return unwritten_; }

private:
  bool note(const std::string& path, bool written);

  std::string dir_;
  std::vector<std::string> unwritten_;
};

std::string format(double value, int precision);
std::string format_pm(double mean, double stddev, int precision);

}  // namespace pkc::bench
