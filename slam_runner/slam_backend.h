#pragma once
// The interface through which the farm runs a SLAM: one call per run, so that any SLAM, embedded
// or external, plugs in.

#include "dataset/sequence.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace maskfarm {

// Which classes' semantic masks are applied at each frame: bit c of applied[f] set = class c is
// masked at frame f (the temporal mask's row f). At most 32 classes.
struct MaskSchedule {
  std::vector<uint32_t> applied;

  static MaskSchedule None(int frames) { return {std::vector<uint32_t>(static_cast<size_t>(frames), 0)}; }
  static MaskSchedule All(int frames, int classes) {
    const uint32_t all = classes >= 32 ? ~0u : ((1u << classes) - 1u);
    return {std::vector<uint32_t>(static_cast<size_t>(frames), all)};
  }
  int Frames() const { return static_cast<int>(applied.size()); }
};

struct FrameResult {
  bool tracked = false;
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();  // when tracked
};

struct RunResult {
  std::vector<FrameResult> frames;  // one per sequence frame
  double seconds = 0.0;             // wall time of the run
  int map_resets = 0;               // times the SLAM lost tracking for good and started a new map
  // How the run ended: "ok", or for an external SLAM "crashed" (signal or non-zero exit),
  // "timeout", "failed" (no usable trajectory). The frames hold what it tracked before that.
  std::string status = "ok";
  int exit_code = 0;
  std::string log_tail;  // the end of its stderr, for a run that did not end well
  int TrackedFrames() const;
};

class SlamBackend {
 public:
  virtual ~SlamBackend() = default;
  virtual std::string Name() const = 0;
  // Runs the SLAM once over the sequence, applying the semantic masks as `schedule` says; `seed`
  // drives its randomness (RANSAC), so the same (sequence, schedule, seed) gives the same run.
  virtual RunResult Run(const Sequence& sequence, const MaskSchedule& schedule, uint64_t seed) = 0;
};

inline int RunResult::TrackedFrames() const {
  int n = 0;
  for (const auto& f : frames) n += f.tracked ? 1 : 0;
  return n;
}

}  // namespace maskfarm
