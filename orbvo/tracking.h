#pragma once
// orbvo's tracking (ORB-SLAM2's Tracking): frame by frame, a pose from the map, or relocalisation
// once lost, and what a lost run does.
//   - Track: ORB-SLAM2's Track() in two stages. A first pose from few, sure points
//     (TrackWithMotionModel: the last frame's points projected with the motion prediction; failing
//     that, TrackReferenceKeyFrame: the newest keyframe's points by descriptor), then the local map
//     searched from it and the pose refined over everything (TrackLocalMap: SearchLocalPoints and
//     PoseOptimization). With two_stage_tracking off, the local map straight from the prediction.
//   - Relocalization: every local map point by descriptor, then a longer RANSAC.
//   - Reset: a young map lost is dropped with its trajectory (ORB-SLAM2's Reset()); one restarted
//     too late leaves the run no trajectory (ORB-SLAM2 on the shared sequences, docs/orbvo.md).
// Departs: a RANSAC in the first stage (ORB-SLAM2 has none; measured, docs/orbvo.md); the reference
// keyframe is the newest; relocalisation searches the local map, not the keyframe database; and
// kReinit, orbvo's earlier rule, starts a new map at the last known pose.

#include "core/run_result.h"
#include "core/temporal_mask.h"
#include "orbvo/camera.h"
#include "orbvo/feature_cache.h"
#include "orbvo/frame.h"
#include "orbvo/initialization.h"
#include "orbvo/local_mapping.h"
#include "orbvo/options.h"
#include "orbvo/orb_matcher.h"
#include "orbvo/pose_estimation.h"
#include "orbvo/tracking_trace.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace maskfarm {

// A copy of a Tracking is a snapshot of the run between two frames: it goes on exactly as the
// original would (the cache, camera and options it refers to must outlive both). Shared prefixes
// (shared_prefixes.h) resume runs from such copies.
class Tracking {
 public:
  Tracking(const FeatureCache& cache, const CameraModel& camera, uint64_t seed, const OrbvoOptions& options);

  // Every frame of the cache, each with the features the mask leaves it.
  RunResult Run(const TemporalMask& mask);

  // Frame by frame: TrackFrame for frames 0, 1, ... in order, with the classes masked on each,
  // until the last frame or Failed(); then Finish() once. Run() is these.
  void TrackFrame(int frame, uint32_t applied_classes);
  bool Failed() const { return failed_; }
  // Appends a TrackingTraceFrame per frame tracked from here on to `trace` (nullptr: none).
  void Trace(TrackingTrace* trace) { trace_ = trace; }
  RunResult Finish();
  // Roughly the memory a copy takes.
  size_t Bytes() const;

 private:
  bool Mono() const { return cache_.Mode() == SensorMode::kMono; }
  void MarkTracked(int frame, const Eigen::Isometry3d& world_to_camera);

  void Track();
  bool StereoInitialization();
  bool MonocularInitialization();
  bool TrackWithMap(PnpResult& estimate);
  bool TrackLocalMapFromPrediction(const Eigen::Isometry3d& predicted, PnpResult& estimate);
  bool TrackInTwoStages(const Eigen::Isometry3d& predicted, PnpResult& estimate);
  bool TrackWithMotionModel(const Eigen::Isometry3d& predicted, std::vector<Match>& matches, PnpResult& pose);
  // The refinement options of the first stage (first_stage_tolerance).
  PnpOptions FirstStagePnp() const;
  bool TrackReferenceKeyFrame(std::vector<Match>& matches, PnpResult& pose);
  bool TrackLocalMap(std::vector<Match>& first, const PnpResult& first_pose, PnpResult& estimate);
  std::vector<MapPoint*> LastFramePoints();
  bool Relocalization(PnpResult& estimate);
  bool EstimateFromMatches(const std::vector<Match>& matches, PnpResult& estimate, const PnpOptions& pnp,
                           int min_inliers);
  void Reinitialize();
  void Reset();
  bool RestartTooLate() const;
  void TraceFrame();
  void TraceLocalSearch(const Eigen::Isometry3d& searched_from, size_t first_stage, const std::vector<Match>& matches,
                        const PnpResult& estimate);

  const FeatureCache& cache_;
  const OrbvoOptions& options_;
  const CameraModel& camera_;
  OrbMatcher matcher_;
  PoseEstimator pose_estimator_;
  LocalMapping local_mapping_;
  MonocularInitializer mono_initializer_;
  RunResult result_;
  // With local_bundle_adjustment, per tracked frame: the keyframe its pose is reported relative
  // to (ORB-SLAM2's mpReferenceKF and mlRelativeFramePoses), so that BA's later moves carry over.
  struct FrameReference {
    int keyframe = -1;
    Eigen::Isometry3d relative = Eigen::Isometry3d::Identity();
  };
  std::vector<FrameReference> references_;

  Frame frame_;
  std::vector<int> first_stage_feature_;  // per pool feature: the frame whose first stage matched it
  std::vector<Match> matches_;            // those of the frame's pose (set and read within a frame)

  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();  // world to camera, last tracked
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();
  bool has_velocity_ = false;
  int last_tracked_ = -1;
  int lost_streak_ = 0;
  bool lost_ = false;  // kRelocalize: lost until a relocalisation
  int map_resets_ = 0;
  int reset_frame_ = -1;  // the frame of the last reset, until a new map starts
  bool failed_ = false;   // the run gives no trajectory
  TrackingTrace* trace_ = nullptr;
  TrackingTraceFrame local_search_;  // with a trace: the frame's local map columns, the rest unset
  int inliers_ = 0;  // the frame's, when tracked (for the trace)
};

}  // namespace maskfarm
