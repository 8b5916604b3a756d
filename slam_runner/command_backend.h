#pragma once
// Any SLAM binary as a black box: one process per run, fed a masked sequence view, read back
// through the trajectory file it writes (docs/orbslam2.md shows ORB-SLAM2's examples plugged in).

#include "slam_runner/guarded_process.h"
#include "slam_runner/masked_view.h"
#include "slam_runner/slam_backend.h"

#include <chrono>
#include <filesystem>
#include <string>

namespace maskfarm {

struct CommandBackendOptions {
  // Run through /bin/sh -c after substituting {sequence}, {list}, {output}, {seed}, {workdir},
  // {masks} (with view.mask_files: the view's masks folder; else empty), each an absolute path
  // (or number) quoted for the shell, so it stays one word whatever it holds; the same values are
  // in the environment as MASKFARM_SEQUENCE, MASKFARM_LIST, ...
  std::string command;
  std::string trajectory_format = "tum";  // "kitti": one 3x4 pose per line, frame order
  double timeout_seconds = 600.0;
  std::string work_dir;                   // per-run scratch folders are made (and removed) here
  SensorMode mode = SensorMode::kRgbd;
  MaskedViewOptions view;
};

class CommandBackend : public SlamBackend {
 public:
  explicit CommandBackend(CommandBackendOptions options) : options_(std::move(options)) {}
  std::string Name() const override { return "command"; }
  // Never throws for what the SLAM does: a crash, a hang (killed at the timeout), a missing or
  // garbage trajectory end as a RunResult with that status and the poses it did produce.
  RunResult Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) override;

 private:
  int RunCommand(const std::vector<Placeholder>& values, const std::filesystem::path& log) const;

  CommandBackendOptions options_;
  int runs_ = 0;
};


// What every external run starts with: a scratch folder of its own (`number` makes it unique in
// this process), the masked view written into it, the result sized to the sequence.
struct ExternalRun {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::filesystem::path dir;
  SequenceView view;
  std::string output;  // dir/trajectory.txt, for the SLAM to write
  RunResult result;
};
ExternalRun StartExternalRun(const Sequence& sequence, const TemporalMask& mask,
                             const CommandBackendOptions& options, int number);
// Its wall time into the result, the folder removed.
RunResult EndExternalRun(ExternalRun& run);

// Reads the trajectory a run wrote to `output` into `result.frames` (stamps mapped back through
// `clock`). No file, or one that is not a trajectory, makes the run failed, saying why in its log
// tail; an empty one is a run that tracked nothing.
void CollectTrajectory(const Sequence& sequence, const std::string& output, const std::string& format,
                       const ViewClock& clock, RunResult& result);

}  // namespace maskfarm
