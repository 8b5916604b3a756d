#pragma once
// Runs that share work. A run's state before frame f depends only on its seed and on the features
// the mask left frames 0..f-1, so two runs of one seed whose masks agree on those frames do the
// same work up to f. A mask's bit for a class on a frame where no feature of the class is in the
// pool changes nothing (the class covers no feature to drop), so masks are compared on the
// classes each frame holds: masks that agree there are the same run.
//
// SharedPrefixRuns keeps, per seed, the path of the last run: its effective masks per frame and a
// snapshot of the tracking every checkpoint_frames frames (a copy of the Tracking, tracking.h). A
// new run of that seed resumes from the deepest snapshot before the first frame where it differs,
// and one that does not differ at all is the last run's result. Runs given in lexicographic
// order of their masks (the farm's workers get them so, annotator/run_executor.h) walk the tree
// of their prefixes depth first: each run shares the longest prefix there is with the one before.
// Results are those of RunOrbvo, bit for bit (tests/orbvo_test.cc): sharing changes the cost of
// a run, never its result.

#include "core/run_result.h"
#include "core/temporal_mask.h"
#include "orbvo/camera.h"
#include "orbvo/feature_cache.h"
#include "orbvo/options.h"

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

namespace maskfarm {

struct Calibration;
class Tracking;

struct SharedPrefixOptions {
  int checkpoint_frames = 10;      // a snapshot before every frame that is a multiple of this
  size_t max_bytes = size_t{512} << 20;  // snapshots over every seed; the least recently used seed's go first
  void Check() const;              // throws std::invalid_argument
};

// What sharing saved.
struct SharedPrefixStats {
  long runs = 0;
  long frames = 0;          // frames the runs asked for
  long frames_tracked = 0;  // frames actually tracked (the rest came from snapshots)
  long same_runs = 0;       // runs equal to the seed's last one on every frame
  size_t bytes = 0;         // snapshots held now
};

class SharedPrefixRuns {
 public:
  // `cache` must outlive this; the options are checked and copied.
  SharedPrefixRuns(const FeatureCache& cache, const Calibration& calibration, const OrbvoOptions& options,
                   const SharedPrefixOptions& sharing = {});
  ~SharedPrefixRuns();
  SharedPrefixRuns(const SharedPrefixRuns&) = delete;
  SharedPrefixRuns& operator=(const SharedPrefixRuns&) = delete;

  // RunOrbvo(cache, calibration, mask, seed, options), reusing earlier runs' work. `seconds` is
  // the time this call took. Throws std::invalid_argument for a mask of another length.
  RunResult Run(const TemporalMask& mask, uint64_t seed);

  const SharedPrefixStats& Stats() const { return stats_; }
  // The classes whose bits change a run on frame f: those with a feature in the frame's pool.
  uint32_t ClassesPresent(int frame) const { return present_[static_cast<size_t>(frame)]; }

 private:
  struct Checkpoint {
    int frame;  // the state before this frame
    std::unique_ptr<Tracking> state;
    size_t bytes;
  };
  struct Path {
    std::vector<uint32_t> applied;  // per frame, the classes the last run masked there
    std::vector<Checkpoint> checkpoints;
    std::optional<RunResult> result;  // the last run's
    uint64_t last_used = 0;
  };

  std::vector<uint32_t> Applied(const TemporalMask& mask) const;
  void Keep(Path& path, uint64_t seed, int frame, const Tracking& state);
  bool MakeRoom(size_t bytes, uint64_t keep_seed);
  void Drop(std::vector<Checkpoint>& checkpoints, size_t from);

  const FeatureCache& cache_;
  const OrbvoOptions options_;
  const SharedPrefixOptions sharing_;
  const CameraModel camera_;
  std::vector<uint32_t> present_;
  std::map<uint64_t, Path> paths_;  // by seed
  uint64_t clock_ = 0;
  SharedPrefixStats stats_;
};

}  // namespace maskfarm
