#include "slam_runner/command_backend.h"

#include "evaluation/association.h"
#include "evaluation/trajectory_io.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace maskfarm {

namespace fs = std::filesystem;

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

std::string Tail(const fs::path& path, size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return text.size() > bytes ? text.substr(text.size() - bytes) : text;
}

std::string EnvironmentName(const std::string& placeholder) {
  std::string name = "MASKFARM_";
  for (char c : placeholder) name += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return name;
}

void KillGroup(int) { ::kill(0, SIGKILL); }

// The guardian of a run's process group (in the child of fork): starts the shell and waits for
// it, and dies with the worker, taking the whole group along (PR_SET_PDEATHSIG), so no process a
// run starts outlives the worker, whatever killed it. It ends as the shell ended.
[[noreturn]] void Guard(pid_t worker, const std::string& command,
                        const std::vector<Placeholder>& values, const fs::path& log) {
  ::setpgid(0, 0);
  ::signal(SIGTERM, KillGroup);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != worker) KillGroup(0);
  const pid_t shell = ::fork();
  if (shell == 0) {
    ::signal(SIGTERM, SIG_DFL);
    const int out = ::open((log.parent_path() / "stdout.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out < 0 || err < 0) ::_exit(126);
    ::dup2(out, 1);
    ::dup2(err, 2);
    for (const auto& [name, value] : values) ::setenv(EnvironmentName(name).c_str(), value.c_str(), 1);
    const std::string expanded = ExpandCommand(command, values);
    ::execl("/bin/sh", "sh", "-c", expanded.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (shell > 0 && ::waitpid(shell, &status, 0) < 0 && errno == EINTR) {
  }
  if (shell < 0 || WIFEXITED(status)) ::_exit(shell < 0 ? 126 : WEXITSTATUS(status));
  ::signal(WTERMSIG(status), SIG_DFL);
  ::raise(WTERMSIG(status));
  ::_exit(128 + WTERMSIG(status));
}

// Runs the command under a guardian; kills its group at the deadline, and when it ends (a
// process it left in the background goes with it). Returns the wait status, -1 on timeout, -2
// when no process could be started.
int RunWithTimeout(const std::string& command, const std::vector<Placeholder>& values,
                   const fs::path& log, double timeout_seconds) {
  const pid_t worker = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) return -2;
  if (pid == 0) Guard(worker, command, values, log);
  ::setpgid(pid, pid);  // as the guardian does, so the kills below cannot miss it
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_seconds));
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(-pid, SIGKILL);
  return status;
}

// The poses of the trajectory file, put on the sequence's frames.
void ReadPoses(const Sequence& sequence, const fs::path& file, const std::string& format,
               RunResult& result) {
  Trajectory trajectory;
  try {
    trajectory = format == "kitti" ? ReadKittiTrajectory(file.string())
                                   : ReadTumTrajectory(file.string(), DuplicateStamps::kKeepLast);
  } catch (const EmptyTrajectoryError&) {
    // An empty file (or only comments) is a SLAM that tracked nothing; text that is not a pose is
    // garbage.
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);) {
      const size_t first = line.find_first_not_of(" \t\r");
      if (first != std::string::npos && line[first] != '#') {
        throw std::runtime_error(file.string() + ": no pose line, only '" + line.substr(0, 60) + "'");
      }
    }
    return;
  }
  if (format == "kitti") {
    for (size_t i = 0; i < trajectory.Size() && i < result.frames.size(); ++i) {
      result.frames[i].tracked = true;
      result.frames[i].camera_to_world.linear() = trajectory.orientations[i].toRotationMatrix();
      result.frames[i].camera_to_world.translation() = trajectory.positions[i];
    }
    return;
  }
  for (auto [f, p] : AssociateTum(sequence.Stamps(), trajectory.stamps, kTumMaxDt)) {
    result.frames[f].tracked = true;
    result.frames[f].camera_to_world.linear() = trajectory.orientations[p].toRotationMatrix();
    result.frames[f].camera_to_world.translation() = trajectory.positions[p];
  }
}

}  // namespace

RunResult CommandBackend::Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) {
  const auto start = std::chrono::steady_clock::now();
  RunResult result;
  result.frames.resize(static_cast<size_t>(sequence.Frames()));
  const fs::path run_dir = fs::absolute(options_.work_dir) /
                           ("run-" + std::to_string(::getpid()) + "-" + std::to_string(runs_++));
  fs::remove_all(run_dir);
  fs::create_directories(run_dir);
  const SequenceView view =
      WriteSequenceView(sequence, mask, options_.mode, (run_dir / "view").string(), options_.view);
  const fs::path output = run_dir / "trajectory.txt";
  const fs::path log = run_dir / "stderr.log";
  const std::vector<Placeholder> values = {{"sequence", view.directory},
                                           {"list", view.list},
                                           {"output", output.string()},
                                           {"seed", std::to_string(seed)},
                                           {"workdir", run_dir.string()}};
  const int status = RunWithTimeout(options_.command, values, log, options_.timeout_seconds);
  if (status == -1) {
    result.status = RunStatus::kTimeout;
    result.exit_code = 128 + SIGKILL;
  } else if (status == -2) {
    result.status = RunStatus::kError;
    result.exit_code = -1;
    result.log_tail = "cannot start a process for the SLAM\n";
  } else if (WIFEXITED(status) && (WEXITSTATUS(status) == 126 || WEXITSTATUS(status) == 127)) {
    // The shell's "not executable" and "not found": nothing ran, which is no score of the SLAM.
    result.status = RunStatus::kError;
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0)) {
    result.status = RunStatus::kCrashed;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  // Whatever it wrote before it ended counts: a SLAM that crashes has tracked nothing after.
  if (fs::exists(output)) {
    try {
      ReadPoses(sequence, output, options_.trajectory_format, result);
    } catch (const std::exception& e) {
      result.status = RunStatus::kFailed;
      result.log_tail = std::string("unreadable trajectory: ") + e.what() + "\n";
      for (auto& frame : result.frames) frame.tracked = false;
    }
  } else {
    // Said whatever else happened: a SLAM that spins until the timeout has usually failed to
    // open its input and will never write one.
    if (result.status == RunStatus::kOk) result.status = RunStatus::kFailed;
    result.log_tail = "the SLAM wrote no trajectory file (" + output.string() + ")\n";
  }
  if (result.status != RunStatus::kOk) result.log_tail += Tail(log, 2000);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::error_code ignored;
  fs::remove_all(run_dir, ignored);
  return result;
}

}  // namespace maskfarm
