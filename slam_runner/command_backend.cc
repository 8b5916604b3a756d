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

namespace {

// The last `bytes` of a file (all of it when shorter; nothing when it cannot be read).
std::string FileTail(const std::string& path, size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return text.size() > bytes ? text.substr(text.size() - bytes) : text;
}

}  // namespace

// Returns the wait status, -1 on timeout, -2 when no process could be started.
int CommandBackend::RunCommand(const std::vector<Placeholder>& values, const fs::path& log) const {
  GuardedProcess process = StartGuarded({options_.command, values, log.string(),
                                         (log.parent_path() / "stdout.log").string()});
  if (process.pid < 0) return -2;
  return WaitGuarded(process, std::chrono::steady_clock::now() +
                                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(options_.timeout_seconds)));
}

namespace {

// The poses of the trajectory file, put on the sequence's frames.
void ReadPoses(const Sequence& sequence, const fs::path& file, const std::string& format,
               const ViewClock& clock, RunResult& result) {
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
  for (double& stamp : trajectory.stamps) stamp = clock.Original(stamp);
  for (auto [f, p] : AssociateTum(sequence.Stamps(), trajectory.stamps, kTumMaxDt)) {
    result.frames[f].tracked = true;
    result.frames[f].camera_to_world.linear() = trajectory.orientations[p].toRotationMatrix();
    result.frames[f].camera_to_world.translation() = trajectory.positions[p];
  }
}

}  // namespace

void CollectTrajectory(const Sequence& sequence, const std::string& output, const std::string& format,
                       const ViewClock& clock, RunResult& result) {
  // Whatever it wrote before it ended counts: a SLAM that crashes has tracked nothing after.
  if (fs::exists(output)) {
    try {
      ReadPoses(sequence, output, format, clock, result);
    } catch (const std::exception& e) {
      result.status = RunStatus::kFailed;
      result.log_tail = std::string("unreadable trajectory: ") + e.what() + "\n";
      for (auto& frame : result.frames) frame.tracked = false;
    }
  } else {
    // Said whatever else happened: a SLAM that spins until the timeout has usually failed to
    // open its input and will never write one.
    if (result.status == RunStatus::kOk) result.status = RunStatus::kFailed;
    result.log_tail = "the SLAM wrote no trajectory file (" + output + ")\n";
  }
}

ExternalRun StartExternalRun(const Sequence& sequence, const TemporalMask& mask,
                             const CommandBackendOptions& options, int number) {
  ExternalRun run;
  run.result.frames.resize(static_cast<size_t>(sequence.Frames()));
  run.dir = fs::absolute(options.work_dir) / ("run-" + std::to_string(::getpid()) + "-" + std::to_string(number));
  fs::remove_all(run.dir);
  fs::create_directories(run.dir);
  run.view = WriteSequenceView(sequence, mask, options.mode, (run.dir / "view").string(), options.view);
  run.output = (run.dir / "trajectory.txt").string();
  return run;
}

RunResult EndExternalRun(ExternalRun& run) {
  run.result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - run.start).count();
  std::error_code ignored;
  fs::remove_all(run.dir, ignored);
  return std::move(run.result);
}

RunResult CommandBackend::Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) {
  ExternalRun run = StartExternalRun(sequence, mask, options_, runs_++);
  RunResult& result = run.result;
  const fs::path& run_dir = run.dir;
  const SequenceView& view = run.view;
  const fs::path output = run.output;
  const fs::path log = run_dir / "stderr.log";
  const std::vector<Placeholder> values = {{"sequence", view.directory},
                                           {"list", view.list},
                                           {"output", output.string()},
                                           {"seed", std::to_string(seed)},
                                           {"workdir", run_dir.string()},
                                           {"masks", view.masks}};
  const int status = RunCommand(values, log);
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
  CollectTrajectory(sequence, output.string(), options_.trajectory_format, view.clock, result);
  if (result.status != RunStatus::kOk) result.log_tail += FileTail(log.string(), 2000);
  return EndExternalRun(run);
}

}  // namespace maskfarm
