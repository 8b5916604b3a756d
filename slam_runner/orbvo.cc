#include "slam_runner/orbvo.h"

#include "core/enum_names.h"
#include "slam_runner/feature_selection.h"
#include "slam_runner/hamming.h"
#include "slam_runner/image_grid.h"
#include "slam_runner/orbvo_map.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

namespace maskfarm {

namespace {

constexpr EnumName<OrbvoOptions::LostRule> kLostRuleNames[] = {
    {OrbvoOptions::LostRule::kRelocalize, "relocalize"}, {OrbvoOptions::LostRule::kReinit, "reinit"}};

}  // namespace

OrbvoOptions::LostRule ParseLostRule(const std::string& name) { return ParseName(kLostRuleNames, name, "lost rule"); }
std::string LostRuleName(OrbvoOptions::LostRule rule) { return NameOf(kLostRuleNames, rule); }

void OrbvoOptions::Check() const {
  if (reset_max_keyframes < 0) throw std::invalid_argument("orbvo reset_max_keyframes must be >= 0");
  if (reset_restart_frames < -1) throw std::invalid_argument("orbvo reset_restart_frames must be >= -1");
  if (features < 50) throw std::invalid_argument("orbvo features must be >= 50");
  if (min_tracking_inliers < 6) throw std::invalid_argument("orbvo min_tracking_inliers must be >= 6");
  if (local_keyframes < 1) throw std::invalid_argument("orbvo local_keyframes must be >= 1");
  if (remember_keyframes < 0) throw std::invalid_argument("orbvo remember_keyframes must be >= 0");
  if (th_depth < 0) throw std::invalid_argument("orbvo th_depth must be >= 0");
  if (!(match_radius > 0)) throw std::invalid_argument("orbvo match_radius must be > 0");
  if (!(match_ratio > 0 && match_ratio <= 1)) throw std::invalid_argument("orbvo match_ratio must be in (0, 1]");
}

namespace {

struct Match {
  MapPoint* point;
  uint32_t feature;  // index into the frame's pool
  bool in_newest;    // the point belongs to the newest keyframe
};

// The selected features of the current frame, indexed on a coarse grid for projection search.
class FrameIndex {
 public:
  static constexpr int kCell = 16;

  void Build(const FrameFeatures& frame, const std::vector<uint32_t>& selected, int width, int height) {
    cols_ = GridCells(width, kCell);
    rows_ = GridCells(height, kCell);
    start_.assign(static_cast<size_t>(cols_ * rows_) + 1, 0);
    for (uint32_t i : selected) ++start_[static_cast<size_t>(CellOf(frame.x[i], frame.y[i])) + 1];
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    items_.resize(selected.size());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t i : selected) items_[fill[static_cast<size_t>(CellOf(frame.x[i], frame.y[i]))]++] = i;
  }

  template <typename Visit>
  void ForEachNear(double x, double y, double radius, Visit visit) const {
    const int x0 = std::max(0, static_cast<int>((x - radius) / kCell));
    const int x1 = std::min(cols_ - 1, static_cast<int>((x + radius) / kCell));
    const int y0 = std::max(0, static_cast<int>((y - radius) / kCell));
    const int y1 = std::min(rows_ - 1, static_cast<int>((y + radius) / kCell));
    for (int cy = y0; cy <= y1; ++cy) {
      for (int cx = x0; cx <= x1; ++cx) {
        const size_t c = static_cast<size_t>(cy * cols_ + cx);
        for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) visit(items_[k]);
      }
    }
  }

 private:
  int CellOf(float x, float y) const { return GridCell(x, y, kCell, cols_, rows_); }
  int cols_ = 0, rows_ = 0;
  std::vector<uint32_t> start_, items_;
};

class Tracker {
 public:
  Tracker(const FeatureCache& cache, const Calibration& calibration, uint64_t seed,
          const OrbvoOptions& options)
      : cache_(cache),
        calibration_(calibration),
        options_(options),
        rng_(seed * 0x9e3779b97f4a7c15ULL + 0x2545f4914f6cdd1dULL),
        map_(options.local_keyframes) {
    camera_ = {calibration.fx, calibration.fy, calibration.cx, calibration.cy};
    for (int l = 0; l < 16; ++l) scale2_[l] = std::pow(cache.ScaleFactor(), 2 * l);
    map_.Remember(options.remember_keyframes);
    // A real stereo rig's baseline; for RGB-D a virtual one of 8 cm, as ORB-SLAM2's Kinect settings.
    bf_ = calibration.fx * (cache.Mode() == SensorMode::kStereo && calibration.baseline > 0
                                ? calibration.baseline
                                : 0.08);
    close_depth_ = options.th_depth > 0 ? options.th_depth * bf_ / camera_.fx
                                        : std::numeric_limits<double>::infinity();
  }

  RunResult Run(const TemporalMask& mask) {
    const auto start = std::chrono::steady_clock::now();
    RunResult result;
    result.frames.resize(static_cast<size_t>(cache_.Frames()));
    for (int f = 0; f < cache_.Frames(); ++f) {
      frame_ = f;
      features_ = &cache_.Frame(f);
      SelectFeatures(*features_, cache_.Cells(), mask.ClassBits(f),
                     options_.features, selected_);
      Track(result);
      if (failed_) break;
    }
    if (failed_) result.frames.assign(result.frames.size(), FrameResult{});
    result.map_resets = map_resets_;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }

 private:
  bool Mono() const { return cache_.Mode() == SensorMode::kMono; }

  void MarkTracked(RunResult& result, int frame, const Eigen::Isometry3d& world_to_camera) {
    auto& r = result.frames[static_cast<size_t>(frame)];
    r.tracked = true;
    r.camera_to_world = world_to_camera.inverse();
  }

  void Track(RunResult& result) {
    if (map_.Empty()) {
      if (Mono() ? InitializeMono(result) : InitializeWithDepth()) {
        MarkTracked(result, frame_, pose_);
        failed_ = RestartTooLate();
        reset_frame_ = -1;
      }
      return;
    }
    PnpResult estimate;
    // Lost, as ORB-SLAM2: only relocalisation brings the run back.
    const bool tracked = lost_ ? Relocalize(estimate) : TrackLocalMap(estimate) || Relocalize(estimate);
    if (tracked) {
      lost_ = false;
      lost_streak_ = 0;
      velocity_ = estimate.world_to_camera * pose_.inverse();
      has_velocity_ = frame_ == last_tracked_ + 1;
      pose_ = estimate.world_to_camera;
      last_tracked_ = frame_;
      MarkTracked(result, frame_, pose_);
      for (size_t k = 0; k < matches_.size(); ++k) {
        if (estimate.inlier[k]) matches_[k].point->tracked_frame = frame_;
      }
      if (NeedKeyframe(estimate)) InsertKeyframe(estimate);
      return;
    }
    has_velocity_ = false;
    if (options_.lost == OrbvoOptions::LostRule::kReinit) {
      Reinitialize(result);
    } else if (keyframes_made_ <= options_.reset_max_keyframes) {
      Reset(result);
    } else {
      lost_ = true;
    }
  }

  // kReinit: keep trying to relocalise; once enough features have been seen for a few frames
  // without success, give the map up and start a new one from the last known pose.
  void Reinitialize(RunResult& result) {
    if (++lost_streak_ >= options_.frames_before_new_map && HasEnoughForMap()) {
      map_.Clear();
      mono_reference_.clear();
      ++map_resets_;
      if (!Mono() && InitializeWithDepth()) MarkTracked(result, frame_, pose_);
    }
  }

  // ORB-SLAM2 on the shared sequences: a reset followed at once (within a frame) by a new map
  // leaves the frames from there on; one followed by 9 or more frames without a map leaves no
  // trajectory (every run, every such mask). The cause is not known (raulmur/ORB_SLAM2#123 is a
  // crash soon after a reset); a run that restarts later than reset_restart_frames fails.
  bool RestartTooLate() const {
    return reset_frame_ >= 0 && options_.reset_restart_frames >= 0 &&
           frame_ - reset_frame_ - 1 > options_.reset_restart_frames;
  }

  // kRelocalize with a young map: ORB-SLAM2's Reset(). The map and the trajectory so far go; the
  // next frame starts a new map at the origin.
  void Reset(RunResult& result) {
    reset_frame_ = frame_;
    map_.Clear();
    mono_reference_.clear();
    ++map_resets_;
    for (int f = 0; f < frame_; ++f) result.frames[static_cast<size_t>(f)] = FrameResult{};
    pose_ = Eigen::Isometry3d::Identity();
    keyframes_made_ = 0;
    last_tracked_ = -1;
  }

  bool HasEnoughForMap() const {
    if (Mono()) return static_cast<int>(selected_.size()) >= 2 * options_.mono_init_min_points;
    if (static_cast<int>(selected_.size()) < options_.min_init_features) return false;
    int with_depth = 0;
    for (uint32_t i : selected_) with_depth += features_->depth[i] > 0 ? 1 : 0;
    return with_depth >= options_.min_map_features;
  }

  Eigen::Vector3d Unproject(double x, double y, double z) const {
    return {(x - camera_.cx) / camera_.fx * z, (y - camera_.cy) / camera_.fy * z, z};
  }

  Eigen::Vector3d Backproject(uint32_t i) const {
    return Unproject(features_->x[i], features_->y[i], features_->depth[i]);
  }

  // The best two descriptor matches among the frame's selected features within `radius` pixels of
  // `uv` and at most a pyramid level from `octave`, leaving out those `skip` rejects.
  template <typename Skip>
  BestTwoMatches MatchNear(const Eigen::Vector2d& uv, double radius, int octave, const uint8_t* descriptor,
                           Skip skip) const {
    BestTwoMatches match;
    index_.ForEachNear(uv.x(), uv.y(), radius, [&](uint32_t i) {
      if (skip(i) || std::abs(static_cast<int>(features_->octave[i]) - octave) > 1) return;
      const double dx = features_->x[i] - uv.x(), dy = features_->y[i] - uv.y();
      if (dx * dx + dy * dy > radius * radius) return;
      match.Offer(HammingDistance(descriptor, features_->Descriptor(i)), i, features_->octave[i]);
    });
    return match;
  }

  MapPoint MakePoint(uint32_t i, const Eigen::Vector3d& world) const {
    MapPoint p;
    p.last_seen = next_keyframe_id_ - 1;
    p.tracked_frame = frame_;
    p.position = world;
    std::memcpy(p.descriptor.data(), features_->Descriptor(i), 32);
    p.octave = features_->octave[i];
    return p;
  }

  // RGB-D / stereo: a map from one frame's depth, at the last known pose (identity at the start).
  bool InitializeWithDepth() {
    if (!HasEnoughForMap()) return false;
    Keyframe keyframe;
    keyframe.id = next_keyframe_id_++;
    keyframe.frame = frame_;
    keyframe.world_to_camera = pose_;
    const Eigen::Isometry3d camera_to_world = pose_.inverse();
    for (uint32_t i : selected_) {
      if (features_->depth[i] > 0) keyframe.points.push_back(MakePoint(i, camera_to_world * Backproject(i)));
    }
    keyframe.observed = static_cast<int>(keyframe.points.size());
    map_.Add(std::move(keyframe));
    ++keyframes_made_;
    frames_since_keyframe_ = 0;
    has_velocity_ = false;
    last_tracked_ = frame_;
    return true;
  }

  // A feature keeps the map point that matched it best.
  void Claim(const BestTwoMatches& match, MapPoint& point, bool in_newest) {
    if (match.best >= best_distance_[match.index]) return;
    best_distance_[match.index] = match.best;
    best_point_[match.index] = &point;
    best_newest_[match.index] = in_newest;
  }

  // Where a map point falls in the image from `world_to_camera`, if in front of the camera and
  // inside the image.
  std::optional<Eigen::Vector2d> ProjectIntoImage(const Eigen::Isometry3d& world_to_camera,
                                                  const Eigen::Vector3d& world) const {
    const Eigen::Vector3d p = world_to_camera * world;
    if (p.z() < 0.05) return std::nullopt;
    const Eigen::Vector2d uv = camera_.Project(p);
    if (uv.x() < 0 || uv.y() < 0 || uv.x() >= calibration_.width || uv.y() >= calibration_.height) return std::nullopt;
    return uv;
  }

  // Claims for `point` the frame's selected feature with the closest descriptor, compared with
  // every one (relocalisation, the reference keyframe's stand-in for bag-of-words matching).
  void ClaimByDescriptor(MapPoint& point, double ratio, bool in_newest) {
    BestTwoMatches match;
    for (uint32_t i : selected_) match.Offer(HammingDistance(point.descriptor.data(), features_->Descriptor(i)), i);
    if (match.Accept(kOrbThLow, ratio)) Claim(match, point, in_newest);
  }

  void ClearClaims() {
    best_distance_.assign(features_->count, 256);
    best_point_.assign(features_->count, nullptr);
    best_newest_.assign(features_->count, 0);
  }

  // Appends the claimed (feature, point) pairs to `matches`.
  void CollectClaims(std::vector<Match>& matches) const {
    for (uint32_t i : selected_) {
      if (best_point_[i]) matches.push_back({best_point_[i], i, best_newest_[i] != 0});
    }
  }

  // Projects the local map with `guess` and matches each point to the closest descriptor nearby,
  // leaving out the points and features the first tracking stage matched this frame.
  void SearchByProjection(const Eigen::Isometry3d& guess, double radius_factor, std::vector<Match>& matches) {
    ClearClaims();
    const Keyframe* newest = &map_.Newest();
    const auto taken = [&](uint32_t i) { return first_stage_feature_[i] == frame_; };
    for (Keyframe& keyframe : map_.Keyframes()) {
      for (MapPoint& point : keyframe.points) {
        if (point.matched_frame == frame_) continue;
        const std::optional<Eigen::Vector2d> uv = ProjectIntoImage(guess, point.position);
        if (!uv) continue;
        const double radius = options_.match_radius * radius_factor * std::sqrt(scale2_[point.octave]);
        const BestTwoMatches match = MatchNear(*uv, radius, point.octave, point.descriptor.data(), taken);
        const bool accepted =
            options_.ratio_same_level
                ? match.AcceptAgainstSameLevel(options_.max_descriptor_distance, options_.match_ratio)
                : match.Accept(options_.max_descriptor_distance, options_.match_ratio);
        if (accepted) Claim(match, point, &keyframe == newest);
      }
    }
    CollectClaims(matches);
  }

  void Correspond(const std::vector<Match>& matches) {
    correspondences_.Clear();
    correspondences_.bf = bf_;
    for (const Match& m : matches) {
      correspondences_.world.push_back(m.point->position);
      correspondences_.pixel.emplace_back(features_->x[m.feature], features_->y[m.feature]);
      const float z = features_->depth[m.feature];
      correspondences_.disparity.push_back(!Mono() && z > 0 ? bf_ / z : -1.0);
      correspondences_.scale2.push_back(scale2_[features_->octave[m.feature]]);
    }
  }

  bool EstimateFromMatches(const std::vector<Match>& matches, PnpResult& estimate, int iterations) {
    PnpOptions pnp = options_.pnp;
    pnp.max_iterations = iterations;
    return EstimateFromMatches(matches, estimate, pnp, options_.min_tracking_inliers);
  }

  bool EstimateFromMatches(const std::vector<Match>& matches, PnpResult& estimate, const PnpOptions& pnp,
                           int min_inliers) {
    if (static_cast<int>(matches.size()) < min_inliers) return false;
    Correspond(matches);
    estimate = SolvePnpRansac(correspondences_, camera_, pnp, rng_);
    if (!estimate.ok || estimate.inliers < min_inliers) return false;
    matches_ = matches;
    return true;
  }

  bool TrackLocalMap(PnpResult& estimate) {
    index_.Build(*features_, selected_, calibration_.width, calibration_.height);
    first_stage_feature_.resize(features_->count, -1);
    const Eigen::Isometry3d predicted = has_velocity_ ? velocity_ * pose_ : pose_;
    if (options_.two_stage_tracking) return TrackInTwoStages(predicted, estimate);
    std::vector<Match> matches;
    SearchByProjection(predicted, 1.0, matches);
    if (static_cast<int>(matches.size()) < 2 * options_.min_tracking_inliers) {
      matches.clear();
      SearchByProjection(predicted, 3.0, matches);
    }
    if (static_cast<int>(matches.size()) < 2 * options_.min_tracking_inliers && has_velocity_) {
      matches.clear();
      SearchByProjection(pose_, 3.0, matches);
    }
    return EstimateFromMatches(matches, estimate, options_.pnp.max_iterations);
  }

  // ORB-SLAM2's Track(): a first pose, then the rest of the local map from it. A frame whose first
  // stage fails is lost even where the whole local map would have placed it: that is what loses
  // ORB-SLAM2 at a mask switch once the last frames tracked only the object (docs/orbvo.md).
  bool TrackInTwoStages(const Eigen::Isometry3d& predicted, PnpResult& estimate) {
    std::vector<Match> first;
    PnpResult first_pose;
    if (!FirstPose(predicted, first, first_pose)) return false;
    std::vector<Match> matches;
    for (size_t k = 0; k < first.size(); ++k) {
      if (!first_pose.inlier[k]) continue;
      matches.push_back(first[k]);
      first[k].point->matched_frame = frame_;
      first_stage_feature_[first[k].feature] = frame_;
    }
    SearchByProjection(first_pose.world_to_camera, 1.0, matches);
    return RefineFromFirstPose(matches, first_pose.world_to_camera, estimate);
  }

  // ORB-SLAM2's PoseOptimization: the pose refined over every match from the first stage's, without
  // a second RANSAC. A RANSAC over the whole local map can settle on a smaller, wrong consensus: on
  // the 300-frame inversion render's oracle with seed 8 it kept 221 of 878 matches where the first
  // stage had 497 of 547, and the pose jumped 11 cm.
  bool RefineFromFirstPose(const std::vector<Match>& matches, const Eigen::Isometry3d& first_pose,
                           PnpResult& estimate) {
    if (static_cast<int>(matches.size()) < options_.min_tracking_inliers) return false;
    Correspond(matches);
    estimate = PnpResult{};
    estimate.world_to_camera = first_pose;
    estimate.inlier.assign(matches.size(), 1);
    RefinePose(correspondences_, camera_, options_.pnp, estimate);
    estimate.ok = estimate.inliers >= options_.min_tracking_inliers;
    if (estimate.ok) matches_ = matches;
    return estimate.ok;
  }

  // ORB-SLAM2's TrackWithMotionModel (a window of 15 pixels, 30 if fewer than 20 points match; 10
  // inliers), or, without a motion or when that fails, TrackReferenceKeyFrame (15 matches, 10
  // inliers). ORB-SLAM2 has no RANSAC; orbvo keeps one here, on these few consistent points.
  bool FirstPose(const Eigen::Isometry3d& predicted, std::vector<Match>& matches, PnpResult& pose) {
    constexpr int kMinMatches = 20, kMinKeyframeMatches = 15, kMinInliers = 10;
    const PnpOptions& pnp = options_.pnp;
    if (has_velocity_) {
      const std::vector<MapPoint*> last = LastFramePoints();
      for (const double radius : {15.0, 30.0}) {
        matches.clear();
        MatchLastFrame(last, predicted, radius, matches);
        if (static_cast<int>(matches.size()) >= kMinMatches) break;
      }
      if (static_cast<int>(matches.size()) >= kMinMatches &&
          EstimateFromMatches(matches, pose, pnp, kMinInliers)) {
        return true;
      }
    }
    matches.clear();
    MatchNewestKeyframe(matches);
    return static_cast<int>(matches.size()) >= kMinKeyframeMatches &&
           EstimateFromMatches(matches, pose, pnp, kMinInliers);
  }

  // The points the last tracked frame had: its inliers and those its keyframe made.
  std::vector<MapPoint*> LastFramePoints() {
    std::vector<MapPoint*> points;
    for (Keyframe& keyframe : map_.Keyframes()) {
      for (MapPoint& point : keyframe.points) {
        if (point.tracked_frame == last_tracked_) points.push_back(&point);
      }
    }
    return points;
  }

  // ORB-SLAM2's SearchByProjection from the last frame: the best descriptor within the window, at
  // most a level away, Hamming <= 100, no ratio test.
  void MatchLastFrame(const std::vector<MapPoint*>& points, const Eigen::Isometry3d& guess, double radius0,
                      std::vector<Match>& matches) {
    ClearClaims();
    for (MapPoint* point : points) {
      const std::optional<Eigen::Vector2d> uv = ProjectIntoImage(guess, point->position);
      if (!uv) continue;
      const double radius = radius0 * std::sqrt(scale2_[point->octave]);
      const BestTwoMatches match =
          MatchNear(*uv, radius, point->octave, point->descriptor.data(), [](uint32_t) { return false; });
      if (match.best <= kOrbThHigh) Claim(match, *point, false);
    }
    CollectClaims(matches);
  }

  // ORB-SLAM2's TrackReferenceKeyFrame matches the reference keyframe's points by their
  // bag-of-words node; here by descriptor against the whole frame (Hamming <= 50, ratio 0.7), the
  // points the newest keyframe observes.
  void MatchNewestKeyframe(std::vector<Match>& matches) {
    ClearClaims();
    const int newest = map_.Newest().id;
    for (Keyframe& keyframe : map_.Keyframes()) {
      for (MapPoint& point : keyframe.points) {
        if (point.last_seen >= newest) ClaimByDescriptor(point, 0.7, &keyframe == &map_.Newest());
      }
    }
    CollectClaims(matches);
  }

  // Lost: match by descriptor alone against every local map point, then a longer RANSAC.
  bool Relocalize(PnpResult& estimate) {
    if (static_cast<int>(selected_.size()) < 2 * options_.min_tracking_inliers) return false;
    std::vector<Match> matches;
    const Keyframe* newest = &map_.Newest();
    ClearClaims();
    for (Keyframe& keyframe : map_.Keyframes()) {
      for (MapPoint& point : keyframe.points) ClaimByDescriptor(point, 0.75, &keyframe == newest);
    }
    CollectClaims(matches);
    if (!EstimateFromMatches(matches, estimate, 3 * options_.pnp.max_iterations)) return false;
    return estimate.inliers >= 2 * options_.min_tracking_inliers;
  }

  bool NeedKeyframe(const PnpResult& estimate) {
    ++frames_since_keyframe_;
    if (!Mono()) return NeedKeyframeLikeOrbSlam2(estimate);
    int newest_matches = 0;
    for (size_t k = 0; k < matches_.size(); ++k) {
      if (estimate.inlier[k] && matches_[k].in_newest) ++newest_matches;
    }
    const auto newest_points = static_cast<double>(map_.Newest().points.size());
    const bool starving = estimate.inliers < 3 * options_.min_tracking_inliers;
    // A monocular keyframe is only useful with parallax: its new points are triangulated.
    if (!starving && Baseline(map_.Newest()) < kMonoMinBaseline) return false;
    return frames_since_keyframe_ >= options_.max_frames_between_keyframes ||
           newest_matches < options_.keyframe_match_ratio * newest_points || starving;
  }

  // ORB-SLAM2's Tracking::NeedNewKeyFrame for RGB-D/stereo, its local mapping taken as always
  // idle: a keyframe when the frame tracks fewer than 75 % of the points the newest keyframe
  // observes (40 % while there is one keyframe), or when fewer than 100 close points are tracked
  // and more than 70 close features are not; never on 15 inliers or fewer. A static camera makes
  // none, so a map that is lost early is reset, as ORB-SLAM2's is.
  bool NeedKeyframeLikeOrbSlam2(const PnpResult& estimate) {
    const double ref = map_.Newest().observed;
    const double ratio = keyframes_made_ < 2 ? 0.4 : 0.75;
    bool need_close = false;
    if (options_.th_depth > 0) {
      const std::vector<uint8_t>& matched = InlierFeatures(estimate);
      int tracked_close = 0, untracked_close = 0;
      for (uint32_t i : selected_) {
        const float z = features_->depth[i];
        if (z > 0 && z < close_depth_) (matched[i] ? tracked_close : untracked_close)++;
      }
      need_close = tracked_close < 100 && untracked_close > 70;
    }
    return (estimate.inliers < ratio * ref || need_close) && estimate.inliers > 15;
  }

  // Per feature of the frame's pool: 1 if it is an inlier match of the estimate. One buffer for
  // the run: this is on every tracked frame's path.
  const std::vector<uint8_t>& InlierFeatures(const PnpResult& estimate) {
    inlier_features_.assign(features_->count, 0);
    for (size_t k = 0; k < matches_.size(); ++k) {
      if (estimate.inlier[k]) inlier_features_[matches_[k].feature] = 1;
    }
    return inlier_features_;
  }

  void InsertKeyframe(const PnpResult& estimate) {
    const std::vector<uint8_t>& matched = InlierFeatures(estimate);
    for (size_t k = 0; k < matches_.size(); ++k) {
      if (estimate.inlier[k]) matches_[k].point->last_seen = next_keyframe_id_;
    }
    Keyframe keyframe;
    keyframe.id = next_keyframe_id_++;
    keyframe.frame = frame_;
    keyframe.world_to_camera = pose_;
    if (Mono()) {
      TriangulateWithPrevious(matched, keyframe);
      keyframe.features = CurrentView(matched);
    } else {
      std::vector<uint8_t> mapped = matched;
      AddClosePoints(mapped, keyframe);
      if (options_.far_points && options_.th_depth > 0) {
        AddFarPoints(mapped, keyframe);
        keyframe.features = UnmappedWithDepth(mapped);
      }
    }
    keyframe.observed = estimate.inliers + static_cast<int>(keyframe.points.size());
    map_.Add(std::move(keyframe));
    ++keyframes_made_;
    frames_since_keyframe_ = 0;
  }

  // An RGB-D/stereo keyframe's new points: of its unmatched features with depth, nearest first,
  // until they are farther than close_depth_ and more than 100 (ORB-SLAM2's rule; every one of
  // them without th_depth).
  void AddClosePoints(std::vector<uint8_t>& mapped, Keyframe& keyframe) const {
    std::vector<std::pair<float, uint32_t>> by_depth;
    for (uint32_t i : selected_) {
      if (!mapped[i] && features_->depth[i] > 0) by_depth.emplace_back(features_->depth[i], i);
    }
    if (options_.th_depth > 0) std::sort(by_depth.begin(), by_depth.end());
    const Eigen::Isometry3d camera_to_world = pose_.inverse();
    for (size_t k = 0; k < by_depth.size(); ++k) {
      if (by_depth[k].first > close_depth_ && k >= 100) break;
      keyframe.points.push_back(MakePoint(by_depth[k].second, camera_to_world * Backproject(by_depth[k].second)));
      mapped[by_depth[k].second] = 1;
    }
  }

  // ORB-SLAM2's local mapping (CreateNewMapPoints) for RGB-D/stereo: a feature the keyframe left
  // unmapped (a far one) becomes a point, from its depth, when one of the 10 newest local keyframes
  // at least a baseline away saw it too: an unmapped feature with depth there that projects onto it,
  // and onto which it projects back, within ORB-SLAM2's 95 % reprojection bound, with the same
  // descriptor. Far points thus enter the map once the camera has moved, not on every keyframe.
  void AddFarPoints(std::vector<uint8_t>& mapped, Keyframe& keyframe) {
    // Indexed again: a frame tracked by relocalisation was never indexed.
    index_.Build(*features_, selected_, calibration_.width, calibration_.height);
    const Eigen::Isometry3d camera_to_world = pose_.inverse();
    const double baseline = bf_ / camera_.fx;
    int neighbours = 0;
    auto& keyframes = map_.Keyframes();
    for (auto it = keyframes.rbegin(); it != keyframes.rend() && neighbours < 10; ++it) {
      if (it->features.empty() || Baseline(*it) < baseline) continue;
      ++neighbours;
      const Eigen::Isometry3d neighbour_to_camera = pose_ * it->world_to_camera.inverse();
      for (KeyframeFeature& seen : it->features) {
        if (seen.mapped || seen.depth <= 0) continue;
        const std::optional<uint32_t> i = FindUnmapped(seen, neighbour_to_camera, mapped);
        if (!i) continue;
        const Eigen::Vector3d world = camera_to_world * Backproject(*i);
        const Eigen::Vector3d back = it->world_to_camera * world;
        if (back.z() < 0.05 || (camera_.Project(back) - seen.pixel).squaredNorm() > ReprojectionBound2(seen.octave)) {
          continue;
        }
        seen.mapped = true;
        mapped[*i] = 1;
        keyframe.points.push_back(MakePoint(*i, world));
        keyframe.points.back().tracked_frame = -1;  // made by local mapping: not the frame's
      }
    }
  }

  // What later keyframes may make far points of: the features left unmapped that have depth.
  std::vector<KeyframeFeature> UnmappedWithDepth(const std::vector<uint8_t>& mapped) const {
    std::vector<KeyframeFeature> view;
    for (uint32_t i : selected_) {
      if (!mapped[i] && features_->depth[i] > 0) view.push_back(ViewOf(i, false));
    }
    return view;
  }

  KeyframeFeature ViewOf(uint32_t i, bool mapped) const {
    KeyframeFeature v;
    v.pixel = {features_->x[i], features_->y[i]};
    std::memcpy(v.descriptor.data(), features_->Descriptor(i), 32);
    v.octave = features_->octave[i];
    v.depth = features_->depth[i];
    v.mapped = mapped;
    return v;
  }

  double ReprojectionBound2(int octave) const { return 5.991 * scale2_[octave]; }  // chi2, 2 dof, 95 %

  // The frame's unmapped feature with depth that matches a neighbour keyframe's feature `seen`,
  // projected from its depth.
  std::optional<uint32_t> FindUnmapped(const KeyframeFeature& seen, const Eigen::Isometry3d& neighbour_to_camera,
                                       const std::vector<uint8_t>& mapped) const {
    const Eigen::Vector3d p = neighbour_to_camera * Unproject(seen.pixel.x(), seen.pixel.y(), seen.depth);
    if (p.z() < 0.05) return std::nullopt;
    const BestTwoMatches match =
        MatchNear(camera_.Project(p), std::sqrt(ReprojectionBound2(seen.octave)), seen.octave, seen.descriptor.data(),
                  [&](uint32_t i) { return mapped[i] || features_->depth[i] <= 0; });
    if (!match.Accept(kOrbThLow, 0.6)) return std::nullopt;
    return match.index;
  }

  // --- Monocular ---------------------------------------------------------------------------

  std::vector<KeyframeFeature> CurrentView(const std::vector<uint8_t>& matched) const {
    std::vector<KeyframeFeature> view;
    for (uint32_t i : selected_) view.push_back(ViewOf(i, matched[i] != 0));
    return view;
  }

  // Brute-force descriptor matches from `view` to the current frame's selected features.
  std::vector<std::pair<size_t, uint32_t>> MatchView(const std::vector<KeyframeFeature>& view,
                                                     const std::vector<uint8_t>* skip) const {
    std::vector<std::pair<size_t, uint32_t>> pairs;
    std::vector<int> taken(features_->count, -1);
    std::vector<int> distance(features_->count, 256);
    for (size_t v = 0; v < view.size(); ++v) {
      if (view[v].mapped) continue;
      BestTwoMatches match;
      for (uint32_t i : selected_) {
        if (!(skip && (*skip)[i])) match.Offer(HammingDistance(view[v].descriptor.data(), features_->Descriptor(i)), i);
      }
      if (!match.Accept(50, 0.8) || match.best >= distance[match.index]) continue;
      distance[match.index] = match.best;
      taken[match.index] = static_cast<int>(v);
    }
    for (uint32_t i : selected_) {
      if (taken[i] >= 0) pairs.emplace_back(static_cast<size_t>(taken[i]), i);
    }
    return pairs;
  }

  // Two-view initialisation: a reference frame, then the first frame with enough parallax; the
  // essential matrix gives the relative pose, the map's scale is set so that the median depth is 1.
  bool InitializeMono(RunResult& result) {
    if (mono_reference_.empty()) {
      if (static_cast<int>(selected_.size()) < 2 * options_.mono_init_min_points) return false;
      mono_reference_ = CurrentView(std::vector<uint8_t>(features_->count, 0));
      mono_reference_frame_ = frame_;
      return false;
    }
    const auto pairs = MatchView(mono_reference_, nullptr);
    if (static_cast<int>(pairs.size()) < options_.mono_init_min_points) {
      mono_reference_.clear();  // the view changed too much: start over from this frame
      return InitializeMono(result);
    }
    std::vector<double> flow;
    std::vector<cv::Point2d> a, b;
    for (auto [v, i] : pairs) {
      a.emplace_back(mono_reference_[v].pixel.x(), mono_reference_[v].pixel.y());
      b.emplace_back(features_->x[i], features_->y[i]);
      flow.push_back(cv::norm(a.back() - b.back()));
    }
    std::nth_element(flow.begin(), flow.begin() + static_cast<long>(flow.size() / 2), flow.end());
    if (flow[flow.size() / 2] < options_.mono_init_parallax_px) return false;
    const cv::Matx33d K(camera_.fx, 0, camera_.cx, 0, camera_.fy, camera_.cy, 0, 0, 1);
    cv::Mat inliers;
    const cv::Mat e = cv::findEssentialMat(a, b, K, cv::RANSAC, 0.999, 1.0, inliers);
    if (e.rows != 3) return false;
    cv::Mat r, t;
    cv::recoverPose(e, a, b, K, r, t, inliers);
    Eigen::Isometry3d second = Eigen::Isometry3d::Identity();  // reference camera -> current camera
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) second.linear()(i, j) = r.at<double>(i, j);
      second.translation()(i) = t.at<double>(i);
    }
    std::vector<Eigen::Vector3d> points;
    std::vector<uint32_t> owners;
    for (size_t k = 0; k < pairs.size(); ++k) {
      if (!inliers.at<uint8_t>(static_cast<int>(k))) continue;
      Eigen::Vector3d x;
      if (Triangulate(Eigen::Isometry3d::Identity(), second, mono_reference_[pairs[k].first].pixel,
                      {features_->x[pairs[k].second], features_->y[pairs[k].second]}, x)) {
        points.push_back(x);
        owners.push_back(pairs[k].second);
      }
    }
    if (static_cast<int>(points.size()) < options_.mono_init_min_points) return false;
    std::vector<double> depths;
    for (const auto& x : points) depths.push_back(x.z());
    std::nth_element(depths.begin(), depths.begin() + static_cast<long>(depths.size() / 2), depths.end());
    const double scale = 1.0 / depths[depths.size() / 2];
    second.translation() *= scale;
    // The reference frame sits at the last known pose (identity at the start).
    const Eigen::Isometry3d reference_pose = pose_;
    Keyframe first_keyframe;
    first_keyframe.id = next_keyframe_id_++;
    first_keyframe.frame = mono_reference_frame_;
    first_keyframe.world_to_camera = reference_pose;
    first_keyframe.features = mono_reference_;
    Keyframe keyframe;
    keyframe.id = next_keyframe_id_++;
    keyframe.frame = frame_;
    keyframe.world_to_camera = second * reference_pose;
    const Eigen::Isometry3d reference_to_world = reference_pose.inverse();
    std::vector<uint8_t> matched(features_->count, 0);
    for (size_t k = 0; k < points.size(); ++k) {
      keyframe.points.push_back(MakePoint(owners[k], reference_to_world * (scale * points[k])));
      matched[owners[k]] = 1;
    }
    keyframe.features = CurrentView(matched);
    map_.Add(std::move(first_keyframe));
    pose_ = keyframe.world_to_camera;
    map_.Add(std::move(keyframe));
    keyframes_made_ += 2;
    MarkTracked(result, mono_reference_frame_, reference_pose);
    mono_reference_.clear();
    frames_since_keyframe_ = 0;
    has_velocity_ = false;
    last_tracked_ = frame_;
    return true;
  }

  // Linear triangulation of one point seen from two world-to-camera poses; accepted when it lies in
  // front of both cameras with a small reprojection error and enough parallax.
  bool Triangulate(const Eigen::Isometry3d& pose_a, const Eigen::Isometry3d& pose_b,
                   const Eigen::Vector2d& pixel_a, const Eigen::Vector2d& pixel_b,
                   Eigen::Vector3d& world) const {
    auto row = [&](const Eigen::Isometry3d& pose, const Eigen::Vector2d& px, Eigen::Matrix<double, 2, 4>& out) {
      const Eigen::Matrix<double, 3, 4> p = pose.matrix().topRows<3>();
      const double u = (px.x() - camera_.cx) / camera_.fx, v = (px.y() - camera_.cy) / camera_.fy;
      out.row(0) = u * p.row(2) - p.row(0);
      out.row(1) = v * p.row(2) - p.row(1);
    };
    Eigen::Matrix4d a;
    Eigen::Matrix<double, 2, 4> r;
    row(pose_a, pixel_a, r);
    a.topRows<2>() = r;
    row(pose_b, pixel_b, r);
    a.bottomRows<2>() = r;
    const Eigen::JacobiSVD<Eigen::Matrix4d> svd(a, Eigen::ComputeFullV);
    const Eigen::Vector4d h = svd.matrixV().col(3);
    if (std::abs(h.w()) < 1e-12) return false;
    world = h.head<3>() / h.w();
    const Eigen::Vector3d in_a = pose_a * world, in_b = pose_b * world;
    if (in_a.z() <= 0 || in_b.z() <= 0) return false;
    if ((camera_.Project(in_a) - pixel_a).norm() > 2.0 || (camera_.Project(in_b) - pixel_b).norm() > 2.0) {
      return false;
    }
    const Eigen::Vector3d ray_a = world - pose_a.inverse().translation();
    const Eigen::Vector3d ray_b = world - pose_b.inverse().translation();
    const double cos_parallax = ray_a.normalized().dot(ray_b.normalized());
    return cos_parallax < std::cos(0.5 * M_PI / 180.0);
  }

  // New points for a monocular keyframe: its features that observe no map point, matched with
  // those of the newest earlier keyframe that is far enough away for a useful parallax.
  void TriangulateWithPrevious(const std::vector<uint8_t>& matched, Keyframe& keyframe) {
    const Keyframe* partner = nullptr;
    for (auto it = map_.Keyframes().rbegin(); it != map_.Keyframes().rend(); ++it) {
      partner = &*it;
      if (Baseline(*it) >= kMonoMinBaseline) break;
    }
    if (!partner) return;
    for (auto [v, i] : MatchView(partner->features, &matched)) {
      Eigen::Vector3d x;
      if (Triangulate(partner->world_to_camera, pose_, partner->features[v].pixel,
                      {features_->x[i], features_->y[i]}, x)) {
        keyframe.points.push_back(MakePoint(i, x));
      }
    }
  }

  // Distance between the current camera and a keyframe's, in map units (monocular maps start with
  // a median depth of 1, so this is also a parallax measure).
  double Baseline(const Keyframe& keyframe) const {
    return (keyframe.world_to_camera.inverse().translation() - pose_.inverse().translation()).norm();
  }

  static constexpr double kMonoMinBaseline = 0.03;
  static constexpr int kOrbThHigh = 100, kOrbThLow = 50;  // ORB-SLAM2's ORBmatcher bounds

  const FeatureCache& cache_;
  const Calibration& calibration_;
  const OrbvoOptions& options_;
  PinholeIntrinsics camera_;
  cv::RNG rng_;
  double scale2_[16];
  double bf_ = 0.0;
  double close_depth_ = 0.0;  // metres: ORB-SLAM2's ThDepth (infinite without th_depth)
  LocalMap map_;

  int frame_ = 0;
  const FrameFeatures* features_ = nullptr;
  std::vector<uint32_t> selected_;
  FrameIndex index_;
  std::vector<int> best_distance_;
  std::vector<MapPoint*> best_point_;
  std::vector<uint8_t> best_newest_;
  std::vector<int> first_stage_feature_;  // per pool feature: the frame whose first stage matched it
  PnpCorrespondences correspondences_;
  std::vector<Match> matches_;
  std::vector<uint8_t> inlier_features_;

  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();  // world to camera, last tracked
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();
  bool has_velocity_ = false;
  int last_tracked_ = -1;
  int lost_streak_ = 0;
  bool lost_ = false;       // kRelocalize: lost until a relocalisation
  int keyframes_made_ = 0;  // since the map started (the window keeps only the newest)
  int frames_since_keyframe_ = 0;
  int map_resets_ = 0;
  int next_keyframe_id_ = 0;
  int reset_frame_ = -1;  // the frame of the last reset, until a new map starts
  bool failed_ = false;   // the run gives no trajectory

  std::vector<KeyframeFeature> mono_reference_;
  int mono_reference_frame_ = 0;
};

}  // namespace

RunResult RunOrbvo(const FeatureCache& cache, const Calibration& calibration,
                   const TemporalMask& mask, uint64_t seed, const OrbvoOptions& options) {
  options.Check();
  if (mask.frames != cache.Frames()) {
    throw std::invalid_argument("the temporal mask has " + std::to_string(mask.frames) +
                                " frames, the sequence " + std::to_string(cache.Frames()));
  }
  return Tracker(cache, calibration, seed, options).Run(mask);
}

void OrbvoBackend::SetCache(const Sequence& sequence, std::shared_ptr<const FeatureCache> cache) {
  caches_[sequence.root] = std::move(cache);
}

std::shared_ptr<const FeatureCache> OrbvoBackend::Cache(const Sequence& sequence) {
  auto& cache = caches_[sequence.root];
  if (!cache) cache = std::make_shared<const FeatureCache>(FeatureCache::Build(sequence, cache_options_));
  return cache;
}

RunResult OrbvoBackend::Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) {
  return RunOrbvo(*Cache(sequence), sequence.calibration, mask, seed, options_);
}

}  // namespace maskfarm
