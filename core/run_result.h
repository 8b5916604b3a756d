#pragma once
// What one SLAM run gives back, whichever SLAM ran it (the embedded orbvo or an external one): a
// pose per tracked frame and how the run ended.

#include "core/run_status.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace maskfarm {

struct FrameResult {
  bool tracked = false;
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();  // when tracked
};

struct RunResult {
  std::vector<FrameResult> frames;  // one per sequence frame
  double seconds = 0.0;             // wall time of the run
  int map_resets = 0;               // times the SLAM lost tracking for good and started a new map
  // How the run ended; an external SLAM may also crash, time out or fail (no usable trajectory).
  // The frames hold what it tracked before that.
  RunStatus status = RunStatus::kOk;
  int exit_code = 0;
  std::string log_tail;  // the end of its stderr, for a run that did not end well
  int TrackedFrames() const;
};

inline int RunResult::TrackedFrames() const {
  int n = 0;
  for (const auto& f : frames) n += f.tracked ? 1 : 0;
  return n;
}

}  // namespace maskfarm
