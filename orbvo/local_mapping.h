#pragma once
// Keyframes and the points they make (ORB-SLAM2's LocalMapping, with Tracking::NeedNewKeyFrame and
// Tracking::CreateNewKeyFrame, whose work orbvo does in the same place):
//   - NeedNewKeyFrame: ORB-SLAM2's rule for RGB-D/stereo (its local mapping taken as always idle:
//     the server adapter's trace finds it idle on 88 % of frames, docs/orbvo.md);
//     for monocular orbvo's own, on parallax, match ratio and keyframe age;
//   - InsertKeyFrame: the keyframe's close points (CreateNewKeyFrame's ThDepth rule), far points
//     (CreateNewMapPoints for RGB-D/stereo) or triangulated points (CreateNewMapPoints,
//     monocular); the map's window then drops old keyframes (its culling, local_map.h).
// Departs: run in the tracking thread, frame by frame, so a run is a function of its seed; local
// bundle adjustment for RGB-D, and for stereo only with its switch (options.h), no map
// point culling (measured: it costs fidelity, docs/orbvo.md), no fusion of duplicate points
// (SearchInNeighbors).

#include "core/sensor_mode.h"
#include "orbvo/camera.h"
#include "orbvo/frame.h"
#include "orbvo/local_map.h"
#include "orbvo/options.h"
#include "orbvo/orb_matcher.h"
#include "orbvo/pnp_ransac.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <vector>

namespace maskfarm {

// The counts the last RGB-D/stereo keyframe decision (NeedNewKeyFrame) was made on, for the trace
// (tracking_trace.h); monocular keyframes decide on others.
struct KeyFrameDecision {
  int frame = -1;
  int ref_matches = 0;
  int tracked_close = 0;
  int untracked_close = 0;
};

class LocalMapping {
 public:
  LocalMapping(const CameraModel& camera, const OrbvoOptions& options, SensorMode mode);

  LocalMap& Map() { return map_; }
  const LocalMap& Map() const { return map_; }
  // Keyframes made since the map started, and since the last Reset().
  int KeyframesMade() const { return keyframes_made_; }

  // A new keyframe of `frame` at `world_to_camera`, with the next id, not yet in the map.
  Keyframe NewKeyFrame(int frame, const Eigen::Isometry3d& world_to_camera) {
    Keyframe keyframe;
    keyframe.id = next_keyframe_id_++;
    keyframe.frame = frame;
    keyframe.world_to_camera = world_to_camera;
    return keyframe;
  }
  void AddKeyFrame(Keyframe keyframe);
  // Drops every keyframe; Reset() also starts the count of keyframes made anew (ORB-SLAM2's
  // Reset(), which the young-map rule reads).
  void Clear() { map_.Clear(); }
  void Reset() {
    map_.Clear();
    keyframes_made_ = 0;
  }

  // Whether the tracked frame becomes a keyframe; `matches` and `estimate` are its pose's.
  bool NeedNewKeyFrame(const Frame& frame, const Eigen::Isometry3d& pose, const PnpResult& estimate,
                       const std::vector<Match>& matches);
  const KeyFrameDecision& LastDecision() const { return last_decision_; }
  // With local_bundle_adjustment: keyframe `id`'s pose as last adjusted (null for an unknown id).
  const Eigen::Isometry3d* KeyframePose(int id) const {
    const auto at = static_cast<size_t>(id);
    return id >= 0 && at < keyframe_poses_.size() ? &keyframe_poses_[at] : nullptr;
  }
  // Makes the tracked frame a keyframe with its new points.
  void InsertKeyFrame(Frame& frame, const Eigen::Isometry3d& pose, const PnpResult& estimate,
                      const std::vector<Match>& matches);

 private:
  bool NeedNewKeyFrameMonocular(const Eigen::Isometry3d& pose, const PnpResult& estimate,
                                const std::vector<Match>& matches) const;
  const std::vector<uint8_t>& InlierFeatures(const Frame& frame, const PnpResult& estimate,
                                             const std::vector<Match>& matches);
  void CreateClosePoints(const Frame& frame, const Eigen::Isometry3d& pose, std::vector<uint8_t>& mapped,
                         Keyframe& keyframe) const;
  void CreateNewMapPoints(Frame& frame, const Eigen::Isometry3d& pose, std::vector<uint8_t>& mapped,
                          Keyframe& keyframe);
  std::optional<uint32_t> SearchForFarPoint(const Frame& frame, const KeyframeFeature& seen,
                                            const Eigen::Isometry3d& neighbour_to_camera,
                                            const std::vector<uint8_t>& mapped) const;
  void SetKeyframePose(const Keyframe& keyframe);
  void CreateNewMapPointsMonocular(const Frame& frame, const Eigen::Isometry3d& pose,
                                   const std::vector<uint8_t>& matched, Keyframe& keyframe) const;

  const CameraModel& camera_;
  const OrbvoOptions& options_;
  const SensorMode mode_;
  OrbMatcher matcher_;
  LocalMap map_;
  int next_keyframe_id_ = 0;  // never reused in a run
  int keyframes_made_ = 0;
  int frames_since_keyframe_ = 0;
  std::vector<uint8_t> inlier_features_;
  KeyFrameDecision last_decision_;
  std::vector<Eigen::Isometry3d> keyframe_poses_;  // by keyframe id, with local_bundle_adjustment
};

}  // namespace maskfarm
