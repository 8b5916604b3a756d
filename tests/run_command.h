#pragma once
// Runs the maskfarm executable as a user would: exit code and output.

#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <spawn.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

struct CommandResult {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;      // the signal that killed it
  std::string out;     // stdout and stderr together
};

// `command` through the shell, its stderr with its stdout.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  // The shell exec'd maskfarm: its own status comes back.
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  return result;
}

// `environment`: "NAME=value ..." set for this command only.
inline CommandResult RunMaskfarmWith(const std::string& environment, const std::string& arguments) {
  return RunCommand(environment + " exec " + std::string(MASKFARM_BINARY) + " " + arguments);
}

inline CommandResult RunMaskfarm(const std::string& arguments) { return RunMaskfarmWith("", arguments); }

// Starts maskfarm with `arguments` (split at white space) without waiting: its pid.
inline pid_t SpawnMaskfarm(const std::string& arguments) {
  std::vector<std::string> words = {MASKFARM_BINARY};
  std::istringstream in(arguments);
  for (std::string w; in >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  REQUIRE(posix_spawn(&pid, MASKFARM_BINARY, nullptr, nullptr, argv.data(), environ) == 0);
  return pid;
}
