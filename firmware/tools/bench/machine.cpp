#include "firmware/tools/bench/machine.hpp"

#include <sys/utsname.h>

#include <fstream>
#include <thread>

namespace pkc::bench {

std::string machine_description()
{
  std::string cpu = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  std::string os;
  utsname u{};
  if (uname(&u) == 0) {
    os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " logical CPUs, " + os +
         ", compiler " + __VERSION__;
}

}  // namespace pkc::bench
