#include "slam_runner/guarded_process.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <fstream>
#include <sstream>
#include <thread>

namespace maskfarm {

std::string ShellQuote(const std::string& value) {
  std::string quoted = "'";
  for (char c : value) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string ExpandCommand(const std::string& command, const std::vector<Placeholder>& values) {
  std::string out = command;
  for (const auto& [name, value] : values) {
    const std::string key = "{" + name + "}", quoted = ShellQuote(value);
    for (size_t at = out.find(key); at != std::string::npos; at = out.find(key, at + quoted.size())) {
      out.replace(at, key.size(), quoted);
    }
  }
  return out;
}

namespace {

std::string EnvironmentName(const std::string& placeholder) {
  std::string name = "MASKFARM_";
  for (char c : placeholder) name += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return name;
}

// The guardian's children: the shell, and every process of the run whose parent ended, which
// comes to the guardian as the subreaper (PR_SET_CHILD_SUBREAPER), wherever it went (a daemon of
// setsid leaves the group, not the tree).
std::vector<pid_t> LivingChildren() {
  std::vector<pid_t> children;
  const std::string self = std::to_string(::getpid());
  DIR* proc = ::opendir("/proc");
  if (!proc) return children;
  while (const dirent* entry = ::readdir(proc)) {
    if (!std::isdigit(static_cast<unsigned char>(entry->d_name[0]))) continue;
    std::ifstream stat(std::string("/proc/") + entry->d_name + "/stat");
    std::string line;
    if (!std::getline(stat, line) || line.rfind(')') == std::string::npos) continue;
    std::istringstream fields(line.substr(line.rfind(')') + 2));
    std::string state, ppid;
    fields >> state >> ppid;
    if (ppid == self && state != "Z") children.push_back(static_cast<pid_t>(std::stol(entry->d_name)));
  }
  ::closedir(proc);
  return children;
}

// Kills every descendant: the children, then those that come to the guardian as the children
// die, until none is left.
void KillDescendants() {
  for (;;) {
    while (::waitpid(-1, nullptr, WNOHANG) > 0) {
    }
    const std::vector<pid_t> children = LivingChildren();
    if (children.empty()) return;
    for (pid_t child : children) {
      const pid_t group = ::getpgid(child);
      if (group > 1 && group != ::getpgrp()) ::kill(-group, SIGKILL);  // a group of its own goes whole
      ::kill(child, SIGKILL);
    }
    ::waitpid(-1, nullptr, 0);  // one of them has died (or was reaped just now)
  }
}

// What the guardian waits for: a child ended (SIGCHLD), or the run is stopped (SIGTERM: the
// worker died, or KillGuarded). Blocked and taken by sigwaitinfo, so none is missed.
sigset_t GuardianSignals() {
  sigset_t signals;
  ::sigemptyset(&signals);
  ::sigaddset(&signals, SIGCHLD);
  ::sigaddset(&signals, SIGTERM);
  return signals;
}

// The shell, in the guardian's child: stdin/stdout from `in`/`out` (-1: the log file / as is).
[[noreturn]] void ExecShell(const ProcessSpec& spec, int in, int out) {
  const sigset_t signals = GuardianSignals();
  ::sigprocmask(SIG_UNBLOCK, &signals, nullptr);
  ::signal(SIGTERM, SIG_DFL);
  ::signal(SIGPIPE, SIG_DFL);
  if (out < 0) out = ::open(spec.stdout_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err = ::open(spec.stderr_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (out < 0 || err < 0) ::_exit(126);
  if (in >= 0) ::dup2(in, 0);
  ::dup2(out, 1);
  ::dup2(err, 2);
  for (const auto& [name, value] : spec.values) ::setenv(EnvironmentName(name).c_str(), value.c_str(), 1);
  const std::string expanded = ExpandCommand(spec.command, spec.values);
  ::execl("/bin/sh", "sh", "-c", expanded.c_str(), static_cast<char*>(nullptr));
  ::_exit(127);
}

// The guardian (in the child of fork): starts the shell and waits for it; once it ends, or the
// run is stopped, or the worker dies, kills every process the run started (its subreaper, it
// inherits those that escaped the group), so none outlives the run. It ends as the shell ended.
[[noreturn]] void Guard(pid_t worker, const ProcessSpec& spec, int in, int out) {
  ::setpgid(0, 0);
  ::prctl(PR_SET_CHILD_SUBREAPER, 1);
  ::signal(SIGTERM, SIG_DFL);  // a SIGTERM still pending at the end ends the guardian, no handler
  const sigset_t signals = GuardianSignals();
  ::sigprocmask(SIG_BLOCK, &signals, nullptr);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != worker) ::_exit(126);  // the worker is gone already: start nothing
  const pid_t shell = ::fork();
  if (shell == 0) ExecShell(spec, in, out);
  if (in >= 0) ::close(in);
  if (out >= 0) ::close(out);
  if (shell < 0) ::_exit(126);
  int status = 0;
  bool stopped = false;
  while (::waitpid(shell, &status, WNOHANG) != shell) {
    siginfo_t info;
    if (::sigwaitinfo(&signals, &info) == SIGTERM) {
      stopped = true;
      break;
    }
  }
  KillDescendants();
  ::sigprocmask(SIG_UNBLOCK, &signals, nullptr);
  if (stopped) ::raise(SIGKILL);
  if (WIFEXITED(status)) ::_exit(WEXITSTATUS(status));
  ::signal(WTERMSIG(status), SIG_DFL);
  ::raise(WTERMSIG(status));
  ::_exit(128 + WTERMSIG(status));
}

void ClosePipes(GuardedProcess& p) {
  for (int* fd : {&p.to_child, &p.from_child}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
}

}  // namespace

GuardedProcess StartGuarded(const ProcessSpec& spec) {
  GuardedProcess p;
  int in[2] = {-1, -1}, out[2] = {-1, -1};
  const bool piped = spec.stdout_log.empty();
  if (piped && (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)) return p;
  const pid_t worker = ::getpid();
  p.pid = ::fork();
  if (p.pid == 0) {
    if (piped) {  // our ends: a guardian holding the stdin pipe open would hide our EOF
      ::close(in[1]);
      ::close(out[0]);
    }
    Guard(worker, spec, in[0], out[1]);  // dup2 clears O_CLOEXEC on 0 and 1
  }
  if (piped) {
    ::close(in[0]);
    ::close(out[1]);
    p.to_child = in[1];
    p.from_child = out[0];
  }
  if (p.pid < 0) {
    ClosePipes(p);
    return p;
  }
  ::setpgid(p.pid, p.pid);  // as the guardian does, so the kills below cannot miss it
  return p;
}

int WaitGuarded(GuardedProcess& p, std::chrono::steady_clock::time_point deadline) {
  int status = 0;
  for (;;) {
    if (::waitpid(p.pid, &status, WNOHANG) == p.pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      KillGuarded(p);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(-p.pid, SIGKILL);  // what it left running in the background goes with it
  p.pid = -1;
  ClosePipes(p);
  return status;
}

void KillGuarded(GuardedProcess& p) {
  if (p.pid > 0) {
    // The guardian kills every descendant, then itself; a guardian that does not end within
    // seconds (it cannot be made to) goes with its group.
    ::kill(p.pid, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    int status = 0;
    while (::waitpid(p.pid, &status, WNOHANG) != p.pid) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(-p.pid, SIGKILL);
        while (::waitpid(p.pid, &status, 0) < 0 && errno == EINTR) {
        }
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  p.pid = -1;
  ClosePipes(p);
}

}  // namespace maskfarm
