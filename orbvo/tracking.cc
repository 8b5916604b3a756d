#include "orbvo/tracking.h"

#include "dataset/sequence.h"
#include "orbvo/feature_selection.h"

#include <chrono>
#include <utility>
#include <limits>
#include <optional>

namespace maskfarm {

Tracking::Tracking(const FeatureCache& cache, const CameraModel& camera, uint64_t seed, const OrbvoOptions& options)
    : cache_(cache),
      options_(options),
      camera_(camera),
      matcher_(camera_, options),
      pose_estimator_(camera_, cache.Mode() == SensorMode::kMono, seed),
      local_mapping_(camera_, options, cache.Mode()),
      mono_initializer_(camera_, options) {
  result_.frames.resize(static_cast<size_t>(cache_.Frames()));
}

RunResult Tracking::Run(const TemporalMask& mask) {
  const auto start = std::chrono::steady_clock::now();
  for (int f = 0; f < cache_.Frames() && !failed_; ++f) TrackFrame(f, mask.ClassBits(f));
  RunResult result = Finish();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void Tracking::TrackFrame(int frame, uint32_t applied_classes) {
  frame_.id = frame;
  frame_.features = &cache_.Frame(frame);
  frame_.applied_classes = applied_classes;
  SelectFeatures(*frame_.features, cache_.Cells(), applied_classes, options_.features, frame_.selected);
  inliers_ = 0;
  if (trace_) local_search_ = TrackingTraceFrame{};
  Track();
  if (trace_) TraceFrame();
}

void Tracking::TraceFrame() {
  TrackingTraceFrame t = local_search_;
  t.frame = frame_.id;
  t.keypoints = static_cast<int>(frame_.selected.size());
  t.inliers = inliers_;
  t.keyframes_made = local_mapping_.KeyframesMade();
  const LocalMap& map = local_mapping_.Map();
  if (map.Empty()) {
    trace_->push_back(t);
    return;
  }
  t.state = result_.frames[static_cast<size_t>(frame_.id)].tracked ? 2 : 3;
  const Keyframe& newest = map.Newest();
  if (newest.frame == frame_.id) t.points_made = static_cast<int>(newest.points.size());
  t.reference = newest.id;
  t.ref_points = newest.tracked + static_cast<int>(newest.points.size());
  t.ref_own = static_cast<int>(newest.points.size());
  const KeyFrameDecision& decision = local_mapping_.LastDecision();
  if (decision.frame == frame_.id) {
    t.tracked_close = decision.tracked_close;
    t.untracked_close = decision.untracked_close;
    t.ref_matches = decision.ref_matches;
    // The decision counts the reference's own points only while it counts every point.
    if (decision.ref_matches == t.ref_points) {
      t.ref_own_counted = t.ref_own;
      for (const MapPoint& point : newest.points) {
        t.ref_own_far += (newest.world_to_camera * point.position).z() > camera_.close_depth ? 1 : 0;
      }
    }
  }
  trace_->push_back(t);
}

// The trace's local map columns for the search from `searched_from`, whose first `first_stage`
// matches came from the first stage; only with a trace, as it projects the local map once more.
void Tracking::TraceLocalSearch(const Eigen::Isometry3d& searched_from, size_t first_stage,
                                const std::vector<Match>& matches, const PnpResult& estimate) {
  TrackingTraceFrame& t = local_search_;
  const LocalMap& map = local_mapping_.Map();
  t.local_keyframes = static_cast<int>(map.Keyframes().size());
  for (const Keyframe& keyframe : map.Keyframes()) {
    for (const MapPoint& point : keyframe.points) {
      ++t.local_points;
      if (point.matched_frame != frame_.id && camera_.ProjectIntoImage(searched_from, point.position)) ++t.in_view;
    }
  }
  for (size_t k = 0; k < matches.size() && k < estimate.inlier.size(); ++k) {
    if (!estimate.inlier[k]) {
      ++t.outliers;
    } else {
      (k < first_stage ? t.first_stage_inliers : t.local_search_inliers)++;
    }
  }
}

RunResult Tracking::Finish() {
  for (size_t f = 0; f < references_.size(); ++f) {
    const Eigen::Isometry3d* keyframe = local_mapping_.KeyframePose(references_[f].keyframe);
    if (!keyframe || !result_.frames[f].tracked) continue;
    result_.frames[f].camera_to_world = (references_[f].relative * *keyframe).inverse();
  }
  if (failed_) result_.frames.assign(result_.frames.size(), FrameResult{});
  result_.map_resets = map_resets_;
  return std::move(result_);
}

size_t Tracking::Bytes() const {
  size_t bytes = sizeof(Tracking) + result_.frames.capacity() * sizeof(FrameResult) +
                 first_stage_feature_.capacity() * sizeof(int) + frame_.selected.capacity() * sizeof(uint32_t);
  for (const Keyframe& keyframe : local_mapping_.Map().Keyframes()) {
    bytes += sizeof(Keyframe) + keyframe.points.capacity() * sizeof(MapPoint) +
             keyframe.features.capacity() * sizeof(KeyframeFeature) +
             keyframe.observations.capacity() * sizeof(KeyframeObservation);
  }
  return bytes + references_.capacity() * sizeof(FrameReference);
}

void Tracking::MarkTracked(int frame, const Eigen::Isometry3d& world_to_camera) {
  auto& r = result_.frames[static_cast<size_t>(frame)];
  r.tracked = true;
  r.camera_to_world = world_to_camera.inverse();
  if (!options_.LocalBundleAdjustment(cache_.Mode()) || local_mapping_.Map().Empty()) return;
  references_.resize(result_.frames.size());
  const Keyframe& newest = local_mapping_.Map().Newest();
  // The frame that became a keyframe is the keyframe (ORB-SLAM2's CreateNewKeyFrame).
  const Eigen::Isometry3d relative = newest.frame == frame
                                         ? Eigen::Isometry3d::Identity()
                                         : world_to_camera * newest.world_to_camera.inverse();
  references_[static_cast<size_t>(frame)] = {newest.id, relative};
}

void Tracking::Track() {
  if (local_mapping_.Map().Empty()) {
    if (Mono() ? MonocularInitialization() : StereoInitialization()) {
      MarkTracked(frame_.id, pose_);
      failed_ = RestartTooLate();
      reset_frame_ = -1;
    }
    return;
  }
  PnpResult estimate;
  // Lost, as ORB-SLAM2: only relocalisation brings the run back.
  const bool tracked = lost_ ? Relocalization(estimate) : TrackWithMap(estimate) || Relocalization(estimate);
  if (tracked) {
    lost_ = false;
    lost_streak_ = 0;
    velocity_ = estimate.world_to_camera * pose_.inverse();
    has_velocity_ = frame_.id == last_tracked_ + 1;
    pose_ = estimate.world_to_camera;
    last_tracked_ = frame_.id;
    inliers_ = estimate.inliers;
    MarkTracked(frame_.id, pose_);
    for (size_t k = 0; k < matches_.size(); ++k) {
      if (!estimate.inlier[k]) continue;
      matches_[k].point->tracked_frame = frame_.id;
      matches_[k].point->SetAngle(frame_.features->angle[matches_[k].feature]);
    }
    if (local_mapping_.NeedNewKeyFrame(frame_, pose_, estimate, matches_)) {
      local_mapping_.InsertKeyFrame(frame_, pose_, estimate, matches_);
      if (options_.LocalBundleAdjustment(cache_.Mode())) {
        // The keyframe it became, as BA left it: the next prediction starts there (ORB-SLAM2's
        // UpdateLastFrame), and the frame is reported as the keyframe.
        pose_ = local_mapping_.Map().Newest().world_to_camera;
        MarkTracked(frame_.id, pose_);
      }
    }
    return;
  }
  has_velocity_ = false;
  if (options_.lost == OrbvoOptions::LostRule::kReinit) {
    Reinitialize();
  } else if (local_mapping_.KeyframesMade() <= options_.reset_max_keyframes) {
    Reset();
  } else {
    lost_ = true;
  }
}

bool Tracking::StereoInitialization() {
  if (!CreateInitialMapWithDepth(frame_, camera_, options_, cache_.Mode(), pose_, local_mapping_)) return false;
  has_velocity_ = false;
  last_tracked_ = frame_.id;
  return true;
}

bool Tracking::MonocularInitialization() {
  const std::optional<MonocularMap> map = mono_initializer_.Initialize(frame_, pose_, local_mapping_);
  if (!map) return false;
  pose_ = map->current_pose;
  MarkTracked(map->reference_frame, map->reference_pose);
  has_velocity_ = false;
  last_tracked_ = frame_.id;
  return true;
}

bool Tracking::EstimateFromMatches(const std::vector<Match>& matches, PnpResult& estimate, const PnpOptions& pnp,
                                   int min_inliers) {
  if (!pose_estimator_.Ransac(frame_, matches, pnp, min_inliers, estimate)) return false;
  matches_ = matches;
  return true;
}

bool Tracking::TrackWithMap(PnpResult& estimate) {
  frame_.AssignFeaturesToGrid(camera_);
  first_stage_feature_.resize(frame_.features->count, -1);
  const Eigen::Isometry3d predicted = has_velocity_ ? velocity_ * pose_ : pose_;
  if (options_.two_stage_tracking) return TrackInTwoStages(predicted, estimate);
  return TrackLocalMapFromPrediction(predicted, estimate);
}

// orbvo before the two stages: the local map from the prediction (a window three times wider, then
// from the last pose, where too few match), then one RANSAC over every match.
bool Tracking::TrackLocalMapFromPrediction(const Eigen::Isometry3d& predicted, PnpResult& estimate) {
  LocalMap& map = local_mapping_.Map();
  std::vector<Match> matches;
  matcher_.SearchLocalPoints(frame_, map, predicted, 1.0, first_stage_feature_, matches);
  if (static_cast<int>(matches.size()) < 2 * options_.min_tracking_inliers) {
    matches.clear();
    matcher_.SearchLocalPoints(frame_, map, predicted, 3.0, first_stage_feature_, matches);
  }
  if (static_cast<int>(matches.size()) < 2 * options_.min_tracking_inliers && has_velocity_) {
    matches.clear();
    matcher_.SearchLocalPoints(frame_, map, pose_, 3.0, first_stage_feature_, matches);
  }
  return EstimateFromMatches(matches, estimate, options_.pnp, options_.min_tracking_inliers);
}

// ORB-SLAM2's Track(): a first pose, then the rest of the local map from it. A frame whose first
// stage fails is lost even where the whole local map would have placed it: that is what loses
// ORB-SLAM2 at a mask switch once the last frames tracked only the object (docs/orbvo.md).
bool Tracking::TrackInTwoStages(const Eigen::Isometry3d& predicted, PnpResult& estimate) {
  std::vector<Match> first;
  PnpResult first_pose;
  if (!TrackWithMotionModel(predicted, first, first_pose) && !TrackReferenceKeyFrame(first, first_pose)) {
    return false;
  }
  return TrackLocalMap(first, first_pose, estimate);
}

// ORB-SLAM2's TrackWithMotionModel: a window of th pixels (OrbvoOptions::motion_model_window), 2 th
// if fewer than 20 points match; 10 inliers. ORB-SLAM2 has no RANSAC; orbvo keeps one here, on
// these few consistent points.
bool Tracking::TrackWithMotionModel(const Eigen::Isometry3d& predicted, std::vector<Match>& matches,
                                    PnpResult& pose) {
  constexpr int kMinMatches = 20, kMinInliers = 10;
  if (!has_velocity_) return false;
  const std::vector<MapPoint*> last = LastFramePoints();
  const double th = cache_.Mode() == SensorMode::kStereo ? options_.motion_model_window_stereo
                                                          : options_.motion_model_window;
  for (const double radius : {th, 2 * th}) {
    matches.clear();
    matcher_.SearchByProjection(frame_, last, predicted, radius, matches);
    if (static_cast<int>(matches.size()) >= kMinMatches) break;
  }
  return static_cast<int>(matches.size()) >= kMinMatches &&
         EstimateFromMatches(matches, pose, FirstStagePnp(), kMinInliers);
}

// ORB-SLAM2's TrackReferenceKeyFrame (15 matches, 10 inliers), which matches the reference
// keyframe's points by their bag-of-words node; here by descriptor against the whole frame
// (Hamming <= 50, ratio 0.7), the points the newest keyframe observes.
bool Tracking::TrackReferenceKeyFrame(std::vector<Match>& matches, PnpResult& pose) {
  constexpr int kMinMatches = 15, kMinInliers = 10;
  LocalMap& map = local_mapping_.Map();
  matches.clear();
  matcher_.SearchByDescriptor(frame_, map, map.Newest().id, 0.7, matches);
  return static_cast<int>(matches.size()) >= kMinMatches &&
         EstimateFromMatches(matches, pose, FirstStagePnp(), kMinInliers);
}

PnpOptions Tracking::FirstStagePnp() const {
  PnpOptions pnp = options_.pnp;
  pnp.refine_tolerance = options_.first_stage_tolerance;
  return pnp;
}

// ORB-SLAM2's TrackLocalMap: the first stage's inliers, and the local map's other points searched
// from its pose (SearchLocalPoints), then PoseOptimization over every match from the first stage's
// pose, without a second RANSAC. A RANSAC over the whole local map can settle on a smaller, wrong
// consensus: on the 300-frame inversion render's oracle with seed 8 it kept 221 of 878 matches
// where the first stage had 497 of 547, and the pose jumped 11 cm.
bool Tracking::TrackLocalMap(std::vector<Match>& first, const PnpResult& first_pose, PnpResult& estimate) {
  std::vector<Match> matches;
  for (size_t k = 0; k < first.size(); ++k) {
    if (!first_pose.inlier[k]) continue;
    matches.push_back(first[k]);
    first[k].point->matched_frame = frame_.id;
    first_stage_feature_[first[k].feature] = frame_.id;
  }
  const size_t first_stage = matches.size();
  matcher_.SearchLocalPoints(frame_, local_mapping_.Map(), first_pose.world_to_camera, 1.0, first_stage_feature_,
                             matches);
  const bool tracked = pose_estimator_.PoseOptimization(frame_, matches, first_pose.world_to_camera, options_.pnp,
                                                        options_.min_tracking_inliers, estimate);
  if (trace_) TraceLocalSearch(first_pose.world_to_camera, first_stage, matches, estimate);
  if (!tracked) return false;
  matches_ = matches;
  return true;
}

// The points the last tracked frame had: its inliers and those its keyframe made (ORB-SLAM2's
// mLastFrame.mvpMapPoints).
std::vector<MapPoint*> Tracking::LastFramePoints() {
  std::vector<MapPoint*> points;
  for (Keyframe& keyframe : local_mapping_.Map().Keyframes()) {
    for (MapPoint& point : keyframe.points) {
      if (point.tracked_frame == last_tracked_) points.push_back(&point);
    }
  }
  return points;
}

// Lost: match by descriptor alone against every local map point, then a longer RANSAC.
bool Tracking::Relocalization(PnpResult& estimate) {
  if (static_cast<int>(frame_.selected.size()) < 2 * options_.min_tracking_inliers) return false;
  std::vector<Match> matches;
  matcher_.SearchByDescriptor(frame_, local_mapping_.Map(), std::numeric_limits<int>::min(), 0.75, matches);
  PnpOptions pnp = options_.pnp;
  pnp.max_iterations = 3 * options_.pnp.max_iterations;
  if (!EstimateFromMatches(matches, estimate, pnp, options_.min_tracking_inliers)) return false;
  return estimate.inliers >= 2 * options_.min_tracking_inliers;
}

// kReinit: keep trying to relocalise; once enough features have been seen for a few frames
// without success, give the map up and start a new one from the last known pose.
void Tracking::Reinitialize() {
  if (++lost_streak_ >= options_.frames_before_new_map && HasEnoughForMap(frame_, options_, cache_.Mode())) {
    local_mapping_.Clear();
    mono_initializer_.Clear();
    ++map_resets_;
    if (!Mono() && StereoInitialization()) MarkTracked(frame_.id, pose_);
  }
}

// kRelocalize with a young map: ORB-SLAM2's Reset(). The map and the trajectory so far go; the
// next frame starts a new map at the origin.
void Tracking::Reset() {
  reset_frame_ = frame_.id;
  local_mapping_.Reset();
  mono_initializer_.Clear();
  ++map_resets_;
  for (int f = 0; f < frame_.id; ++f) result_.frames[static_cast<size_t>(f)] = FrameResult{};
  pose_ = Eigen::Isometry3d::Identity();
  last_tracked_ = -1;
}

// ORB-SLAM2 on the shared sequences: a reset followed at once (within a frame) by a new map
// leaves the frames from there on; one followed by 9 or more frames without a map leaves no
// trajectory (every run, every such mask). The cause is not known (raulmur/ORB_SLAM2#123 is a
// crash soon after a reset); a run that restarts later than reset_restart_frames fails.
bool Tracking::RestartTooLate() const {
  return reset_frame_ >= 0 && options_.reset_restart_frames >= 0 &&
         frame_.id - reset_frame_ - 1 > options_.reset_restart_frames;
}

}  // namespace maskfarm
