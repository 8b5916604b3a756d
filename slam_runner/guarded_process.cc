#include "slam_runner/guarded_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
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

void KillGroup(int) { ::kill(0, SIGKILL); }

// The shell, in the guardian's child: stdin/stdout from `in`/`out` (-1: the log file / as is).
[[noreturn]] void ExecShell(const ProcessSpec& spec, int in, int out) {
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

// The guardian (in the child of fork): starts the shell and waits for it, and dies with the
// worker, taking the whole group along, so no process a run starts outlives the worker. It ends
// as the shell ended.
[[noreturn]] void Guard(pid_t worker, const ProcessSpec& spec, int in, int out) {
  ::setpgid(0, 0);
  ::signal(SIGTERM, KillGroup);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != worker) KillGroup(0);
  const pid_t shell = ::fork();
  if (shell == 0) ExecShell(spec, in, out);
  if (in >= 0) ::close(in);
  if (out >= 0) ::close(out);
  int status = 0;
  while (shell > 0 && ::waitpid(shell, &status, 0) < 0 && errno == EINTR) {
  }
  if (shell < 0 || WIFEXITED(status)) ::_exit(shell < 0 ? 126 : WEXITSTATUS(status));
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
    ::kill(-p.pid, SIGKILL);
    int status = 0;
    while (::waitpid(p.pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  p.pid = -1;
  ClosePipes(p);
}

}  // namespace maskfarm
