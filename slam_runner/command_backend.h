#pragma once
// Any SLAM binary as a black box: one process per run, fed a masked sequence view, read back
// through the trajectory file it writes (docs/orbslam2.md shows ORB-SLAM2's examples plugged in).

#include "slam_runner/masked_view.h"
#include "slam_runner/slam_backend.h"

#include <string>

namespace maskfarm {

struct CommandBackendOptions {
  // Run through /bin/sh -c after substituting {sequence}, {list}, {output}, {seed}, {workdir},
  // each an absolute path (or number) quoted for the shell, so it stays one word whatever it holds;
  // the same values are in the environment as MASKFARM_SEQUENCE, MASKFARM_LIST, ...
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
  CommandBackendOptions options_;
  int runs_ = 0;
};

// `value` as one word of /bin/sh: in single quotes, each ' written as '\''.
std::string ShellQuote(const std::string& value);

// Substitutes each {name} placeholder with ShellQuote(value); unknown ones are left as they are.
using Placeholder = std::pair<std::string, std::string>;
std::string ExpandCommand(const std::string& command, const std::vector<Placeholder>& values);

}  // namespace maskfarm
