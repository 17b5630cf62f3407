#pragma once
// Names the machine a benchmark ran on, so figures are never quoted without it.

#include <string>

namespace pkc::bench {

// e.g. "Intel(R) Xeon(R) CPU @ 2.60GHz, 2 logical CPUs, Linux 6.1.0 x86_64, g++ 12.2.0"
std::string machine_description();

}  // namespace pkc::bench
