#pragma once
// The interface through which the farm runs a SLAM: one call per run, so that any SLAM, embedded
// or external, plugs in.

#include "core/run_status.h"
#include "core/temporal_mask.h"
#include "dataset/sequence.h"
#include "evaluation/trajectory.h"

#include <Eigen/Geometry>

#include <cstdint>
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

class SlamBackend {
 public:
  virtual ~SlamBackend() = default;
  virtual std::string Name() const = 0;
  // Runs the SLAM once over the sequence, applying the semantic masks of class c at frame f where
  // mask.At(f, c) is 1; `seed` drives its randomness (RANSAC), so the same (sequence, mask, seed)
  // gives the same run.
  virtual RunResult Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) = 0;
};

// The tracked frames' poses with the frames' stamps.
Trajectory RunTrajectory(const Sequence& sequence, const RunResult& run);

inline int RunResult::TrackedFrames() const {
  int n = 0;
  for (const auto& f : frames) n += f.tracked ? 1 : 0;
  return n;
}

}  // namespace maskfarm
