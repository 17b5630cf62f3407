#pragma once
// Output of the benchmark tool: markdown tables for the terminal and docs, CSV for analysis,
// SVG line plots for the figures (cost over time, joint trajectories with limits shaded).

#include <string>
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
};

bool write_svg(const std::string& path, const Plot& plot);

std::string format(double value, int precision);
std::string format_pm(double mean, double stddev, int precision);

}  // namespace pkc::bench
