#pragma once
// Runs a host tool the way a user would, through the shell, for tests of command-line behaviour.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace pkc::test {

struct CommandResult {
  int exit_status = -1;  // -1: could not be started, or ended by a signal
  std::string output;    // stdout and stderr
};

inline CommandResult run_command(const std::string& command)
{
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) {
    return result;
  }
  std::array<char, 512> buffer{};
  while (fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) {
    result.output += buffer.data();
  }
  const int status = pclose(pipe);
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace pkc::test
