#include "firmware/tools/bench/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace pkc::bench {

std::string MarkdownTable::str() const
{
  std::vector<std::size_t> width(header_.size(), 3);
  for (std::size_t c = 0; c < header_.size(); ++c) {
    width[c] = std::max(width[c], header_[c].size());
    for (const auto& row : rows_) {
      if (c < row.size()) {
        width[c] = std::max(width[c], row[c].size());
      }
    }
  }
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    out << "|";
    for (std::size_t c = 0; c < header_.size(); ++c) {
      const std::string cell = c < cells.size() ? cells[c] : "";
      out << " " << cell << std::string(width[c] - cell.size(), ' ') << " |";
    }
    out << "\n";
  };
  line(header_);
  out << "|";
  for (std::size_t c = 0; c < header_.size(); ++c) {
    out << std::string(width[c] + 2, '-') << "|";
  }
  out << "\n";
  for (const auto& row : rows_) {
    line(row);
  }
  return out.str();
}

bool write_csv(const std::string& path, const std::vector<std::string>& header,
               const std::vector<std::vector<double>>& columns, const std::vector<std::string>& labels)
{
  std::ofstream f(path);
  if (!f) {
    return false;
  }
  for (std::size_t c = 0; c < header.size(); ++c) {
    f << (c ? "," : "") << header[c];
  }
  f << "\n";
  std::size_t rows = labels.size();
  for (const auto& col : columns) {
    rows = std::max(rows, col.size());
  }
  char buf[64];
  for (std::size_t r = 0; r < rows; ++r) {
    if (!labels.empty()) {
      f << (r < labels.size() ? labels[r] : "") << ",";
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c) {
        f << ",";
      }
      if (r < columns[c].size()) {
        std::snprintf(buf, sizeof buf, "%.10g", columns[c][r]);
        f << buf;
      }
    }
    f << "\n";
  }
  f.flush();  // a full disk shows here, not at the last <<
  return static_cast<bool>(f);
}

namespace {

// "Nice" tick spacing: 1, 2 or 5 times a power of ten, about six ticks over the range.
double tick_step(double range)
{
  const double raw = range / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  return (r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0) * mag;
}

// Decimals that tell ticks `step` apart: 0.5 -> 1, 0.02 -> 2, 5 -> 0.
int tick_decimals(double step) { return std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9))); }

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf", "#7f7f7f"};

}  // namespace

bool write_svg(const std::string& path, const Plot& plot)
{
  const double W = 860;
  const double H = 420;
  const double left = 70;
  const double right = 300;
  const double top = 40;
  const double bottom = 55;
  double x0 = std::numeric_limits<double>::infinity();
  double x1 = -x0;
  double y0 = x0;
  double y1 = -x0;
  auto ty = [&](double y) { return plot.log_y ? std::log10(std::max(y, 1e-300)) : y; };
  for (const auto& s : plot.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) {
        continue;
      }
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, ty(s.y[i]));
      y1 = std::max(y1, ty(s.y[i]));
    }
  }
  for (const auto& b : plot.bands) {
    y0 = std::min(y0, ty(b.y_low));
    y1 = std::max(y1, ty(b.y_high));
  }
  if (!(x1 > x0)) {
    x1 = x0 + 1.0;
  }
  if (!(y1 > y0)) {
    y1 = y0 + 1.0;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
  auto py = [&](double y) { return H - bottom - (ty(y) - y0) / (y1 - y0) * (H - top - bottom); };
  auto pyt = [&](double t) { return H - bottom - (t - y0) / (y1 - y0) * (H - top - bottom); };

  std::ofstream f(path);
  if (!f) {
    return false;
  }
  f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
  for (const auto& b : plot.bands) {
    const double ya = std::clamp(pyt(std::clamp(ty(b.y_high), y0, y1)), top, H - bottom);
    const double yb = std::clamp(pyt(std::clamp(ty(b.y_low), y0, y1)), top, H - bottom);
    f << "<rect x='" << left << "' y='" << ya << "' width='" << (W - left - right) << "' height='" << (yb - ya)
      << "' fill='#d62728' fill-opacity='0.15'/>\n";
  }
  f << "<rect x='" << left << "' y='" << top << "' width='" << (W - left - right) << "' height='" << (H - top - bottom)
    << "' fill='none' stroke='black'/>\n";
  const double xs = tick_step(x1 - x0);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-12; x += xs) {
    f << "<line x1='" << px(x) << "' y1='" << (H - bottom) << "' x2='" << px(x) << "' y2='" << (H - bottom + 5)
      << "' stroke='black'/><text x='" << px(x) << "' y='" << (H - bottom + 18) << "' text-anchor='middle'>"
      << format(x, tick_decimals(xs)) << "</text>\n";
  }
  // Logarithmic axes get one tick per decade (at least), labelled with the value itself.
  const double ys = plot.log_y ? std::max(1.0, std::round(tick_step(y1 - y0))) : tick_step(y1 - y0);
  if (plot.log_y && y1 - y0 < 2.5) {
    // Short logarithmic ranges: also mark 2 and 5 times each decade.
    for (double d = std::floor(y0); d <= y1; d += 1.0) {
      for (const double m : {2.0, 5.0}) {
        const double t = d + std::log10(m);
        if (t > y0 && t < y1) {
          char label[32];
          std::snprintf(label, sizeof label, "%g", std::pow(10.0, t));
          f << "<line x1='" << (left - 3) << "' y1='" << pyt(t) << "' x2='" << left << "' y2='" << pyt(t)
            << "' stroke='black'/><text x='" << (left - 8) << "' y='" << (pyt(t) + 4) << "' text-anchor='end'>"
            << label << "</text>\n";
        }
      }
    }
  }
  for (double t = std::ceil(y0 / ys) * ys; t <= y1 + 1e-12; t += ys) {
    char decade[32];
    std::snprintf(decade, sizeof decade, "%g", std::pow(10.0, t));
    const std::string label = plot.log_y ? std::string(decade) : format(t, ys < 0.01 ? 3 : ys < 1 ? 2 : 0);
    f << "<line x1='" << (left - 5) << "' y1='" << pyt(t) << "' x2='" << left << "' y2='" << pyt(t)
      << "' stroke='black'/><line x1='" << left << "' y1='" << pyt(t) << "' x2='" << (W - right) << "' y2='"
      << pyt(t) << "' stroke='#eeeeee'/><text x='" << (left - 8) << "' y='" << (pyt(t) + 4)
      << "' text-anchor='end'>" << label << "</text>\n";
  }
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& s = plot.series[k];
    const char* colour = kColours[k % (sizeof kColours / sizeof kColours[0])];
    f << "<polyline fill='none' stroke='" << colour << "' stroke-width='1.6' points='";
    const std::size_t n = std::min(s.x.size(), s.y.size());
    const std::size_t stride = std::max<std::size_t>(1, n / 2000);
    for (std::size_t i = 0; i < n; i += stride) {
      if (std::isfinite(s.y[i])) {
        f << px(s.x[i]) << "," << py(s.y[i]) << " ";
      }
    }
    f << "'/>\n";
    if (plot.markers) {
      for (std::size_t i = 0; i < n; ++i) {
        if (std::isfinite(s.y[i])) {
          f << "<circle cx='" << px(s.x[i]) << "' cy='" << py(s.y[i]) << "' r='3' fill='" << colour << "'/>\n";
        }
      }
    }
    const double ly = top + 14 + 18 * static_cast<double>(k);
    f << "<line x1='" << (W - right + 12) << "' y1='" << ly << "' x2='" << (W - right + 34) << "' y2='" << ly
      << "' stroke='" << colour << "' stroke-width='2'/><text x='" << (W - right + 40) << "' y='" << (ly + 4) << "'>"
      << s.label << "</text>\n";
  }
  f << "<text x='" << (W - right + left) / 2 << "' y='22' text-anchor='middle' font-size='14'>" << plot.title
    << "</text>\n<text x='" << (left + (W - right)) / 2 << "' y='" << (H - 12) << "' text-anchor='middle'>"
    << plot.x_label << "</text>\n<text transform='translate(18," << (top + H - bottom) / 2
    << ") rotate(-90)' text-anchor='middle'>" << plot.y_label << "</text>\n</svg>\n";
  f.flush();
  return static_cast<bool>(f);
}

bool OutputFiles::csv(const std::string& name, const std::vector<std::string>& header,
                      const std::vector<std::vector<double>>& columns, const std::vector<std::string>& labels)
{
  const std::string path = dir_ + "/" + name;
  return note(path, write_csv(path, header, columns, labels));
}

bool OutputFiles::svg(const std::string& name, const Plot& plot)
{
  const std::string path = dir_ + "/" + name;
  return note(path, write_svg(path, plot));
}

bool OutputFiles::text(const std::string& name, const std::string& content)
{
  const std::string path = dir_ + "/" + name;
  std::ofstream f(path);
  f << content;
  f.close();
  return note(path, static_cast<bool>(f));
}

bool OutputFiles::note(const std::string& path, bool written)
{
  if (!written && std::find(unwritten_.begin(), unwritten_.end(), path) == unwritten_.end()) {
    unwritten_.push_back(path);
  }
  return written;
}

std::string format(double value, int precision)
{
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, value);
  return buf;
}

std::string format_pm(double mean, double stddev, int precision)
{
  return format(mean, precision) + " ± " + format(stddev, precision);
}

}  // namespace pkc::bench
