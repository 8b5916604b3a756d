#pragma once
// An external program run so that it can never outlive its run or the worker that started it:
// in a process group of its own, under a guardian process that is its subreaper
// (PR_SET_CHILD_SUBREAPER: every descendant whose parent ends comes to it, a `setsid` daemon
// too) and that kills every descendant when the program ends, when the run is stopped, and when
// the worker dies (PR_SET_PDEATHSIG), whatever killed the worker. Used by the command backend
// (one process per run) and the server backend (one process per worker).

#include <sys/types.h>

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace maskfarm {

// `value` as one word of /bin/sh: in single quotes, each ' written as '\''.
std::string ShellQuote(const std::string& value);

// Substitutes each {name} placeholder with ShellQuote(value); unknown ones are left as they are.
using Placeholder = std::pair<std::string, std::string>;
std::string ExpandCommand(const std::string& command, const std::vector<Placeholder>& values);

struct ProcessSpec {
  std::string command;              // through /bin/sh -c, placeholders expanded
  std::vector<Placeholder> values;  // also in the environment as MASKFARM_<NAME>
  std::string stderr_log;           // the program's stderr, truncated first
  std::string stdout_log;           // its stdout; empty: stdin and stdout are pipes to us
};

struct GuardedProcess {
  pid_t pid = -1;       // the guardian; also the process group. -1: nothing started
  int to_child = -1;    // the program's stdin, when piped
  int from_child = -1;  // its stdout, when piped
};

// Starts the program. pid -1 when no process could be made.
GuardedProcess StartGuarded(const ProcessSpec& spec);

// Waits for the program to end: its wait status (as the shell ended: exit code, or the signal
// that killed it; 126/127 when the shell could not run it), or -1 when `deadline` came first, in
// which case the group is killed.
int WaitGuarded(GuardedProcess& process, std::chrono::steady_clock::time_point deadline);

// Kills the program and every descendant at once, reaps the guardian, closes the pipes.
void KillGuarded(GuardedProcess& process);

}  // namespace maskfarm
