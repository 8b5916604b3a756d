#include "orbvo/shared_prefixes.h"

#include "orbvo/orbslam2_keypoints.h"
#include "orbvo/orbvo.h"
#include "orbvo/tracking.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

namespace maskfarm {

void SharedPrefixOptions::Check() const {
  if (checkpoint_frames < 1) throw std::invalid_argument("checkpoint_frames must be at least 1");
}

SharedPrefixRuns::SharedPrefixRuns(const FeatureCache& cache, const Calibration& calibration,
                                   const OrbvoOptions& options, const SharedPrefixOptions& sharing)
    : cache_(cache),
      options_(options),
      sharing_(sharing),
      camera_(CameraModel::Of(calibration, cache, options.th_depth)),
      present_(static_cast<size_t>(cache.Frames()), 0) {
  options_.Check();
  sharing_.Check();
  for (int f = 0; f < cache.Frames(); ++f) {
    const FrameFeatures& features = cache.Frame(f);
    // A class covering corners only still changes where a map can start (min_init_keypoints),
    // and, with ORB-SLAM2's extractor, which keypoints the frame has.
    present_[static_cast<size_t>(f)] = features.present;
    for (uint32_t i = 0; i < features.count; ++i) present_[static_cast<size_t>(f)] |= features.classes[i];
  }
}

SharedPrefixRuns::~SharedPrefixRuns() = default;

std::vector<uint32_t> SharedPrefixRuns::Applied(const TemporalMask& mask) const {
  std::vector<uint32_t> applied = mask.FrameBits();
  for (size_t f = 0; f < applied.size(); ++f) applied[f] &= present_[f];
  return applied;
}

RunResult SharedPrefixRuns::Run(const TemporalMask& mask, uint64_t seed) {
  CheckMaskFrames(mask, cache_);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<uint32_t> applied = Applied(mask);
  Path& path = paths_[seed];
  path.last_used = ++clock_;
  ++stats_.runs;
  stats_.frames += cache_.Frames();
  const size_t shared = static_cast<size_t>(
      std::mismatch(applied.begin(), applied.end(), path.applied.begin(), path.applied.end()).first -
      applied.begin());
  if (shared == applied.size() && path.result) {
    ++stats_.same_runs;
    RunResult result = *path.result;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }
  // Snapshots past the first difference belong to another branch.
  const auto deeper = std::find_if(path.checkpoints.begin(), path.checkpoints.end(),
                                   [&](const Checkpoint& c) { return static_cast<size_t>(c.frame) > shared; });
  Drop(path.checkpoints, static_cast<size_t>(deeper - path.checkpoints.begin()));
  path.applied = applied;
  path.result.reset();
  Tracking tracking = path.checkpoints.empty() ? Tracking(cache_, camera_, seed, options_)
                                               : *path.checkpoints.back().state;
  const int first = path.checkpoints.empty() ? 0 : path.checkpoints.back().frame;
  for (int f = first; f < cache_.Frames() && !tracking.Failed(); ++f) {
    if (f > first && f % sharing_.checkpoint_frames == 0) Keep(path, seed, f, tracking);
    tracking.TrackFrame(f, applied[static_cast<size_t>(f)]);
    ++stats_.frames_tracked;
  }
  RunResult result = tracking.Finish();
  path.result = result;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void SharedPrefixRuns::Keep(Path& path, uint64_t seed, int frame, const Tracking& state) {
  const size_t bytes = state.Bytes();
  if (!MakeRoom(bytes, seed)) return;
  path.checkpoints.push_back({frame, std::make_unique<Tracking>(state), bytes});
  stats_.bytes += bytes;
}

// Frees snapshots of the least recently used other seeds until `bytes` more fit.
bool SharedPrefixRuns::MakeRoom(size_t bytes, uint64_t keep_seed) {
  while (stats_.bytes + bytes > sharing_.max_bytes) {
    auto oldest = paths_.end();
    for (auto it = paths_.begin(); it != paths_.end(); ++it) {
      if (it->first == keep_seed || it->second.checkpoints.empty()) continue;
      if (oldest == paths_.end() || it->second.last_used < oldest->second.last_used) oldest = it;
    }
    if (oldest == paths_.end()) return false;
    Drop(oldest->second.checkpoints, 0);
  }
  return true;
}

void SharedPrefixRuns::Drop(std::vector<Checkpoint>& checkpoints, size_t from) {
  for (size_t i = from; i < checkpoints.size(); ++i) stats_.bytes -= checkpoints[i].bytes;
  checkpoints.erase(checkpoints.begin() + static_cast<std::ptrdiff_t>(from), checkpoints.end());
}

}  // namespace maskfarm
