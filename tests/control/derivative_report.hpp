#pragma once
// Collects the worst relative error seen per derivative across a test binary and prints the
// table once at exit (the figures the foundation issue's closing note quotes).

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

namespace pkc::test {

class DerivativeReport {
public:
  static DerivativeReport& instance()
  {
    static DerivativeReport report;
    return report;
  }
  void record(const std::string& name, double error)
  {
    auto& worst = worst_[name];
    worst = std::max(worst, error);
  }
  ~DerivativeReport()
  {
    std::printf("\n%-48s %s\n", "derivative (vs central differences, h = 1e-6)", "worst relative error");
    for (const auto& [name, error] : worst_) {
      std::printf("%-48s %.2e\n", name.c_str(), error);
    }
  }

private:
  std::map<std::string, double> worst_;
};

}  // namespace pkc::test
