#include "orbvo/local_mapping.h"

#include "orbvo/local_bundle_adjustment.h"
#include "orbvo/triangulation.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace maskfarm {

namespace {

// A monocular keyframe needs this baseline (map units) to the keyframe it triangulates with.
constexpr double kMonoMinBaseline = 0.03;

// What later keyframes may make far points of: the features left unmapped that have depth.
std::vector<KeyframeFeature> UnmappedWithDepth(const Frame& frame, const std::vector<uint8_t>& mapped) {
  std::vector<KeyframeFeature> view;
  for (uint32_t i : frame.selected) {
    if (!mapped[i] && frame.features->depth[i] > 0) view.push_back(frame.View(i, false));
  }
  return view;
}

}  // namespace

LocalMapping::LocalMapping(const CameraModel& camera, const OrbvoOptions& options, SensorMode mode)
    : camera_(camera),
      options_(options),
      mode_(mode),
      matcher_(camera, options),
      map_(options.local_keyframes) {
  map_.Remember(options.remember_keyframes);
}

void LocalMapping::AddKeyFrame(Keyframe keyframe) {
  if (options_.LocalBundleAdjustment(mode_)) SetKeyframePose(keyframe);
  map_.Add(std::move(keyframe));
  ++keyframes_made_;
  frames_since_keyframe_ = 0;
}

bool LocalMapping::NeedNewKeyFrame(const Frame& frame, const Eigen::Isometry3d& pose, const PnpResult& estimate,
                                   const std::vector<Match>& matches) {
  ++frames_since_keyframe_;
  if (mode_ == SensorMode::kMono) return NeedNewKeyFrameMonocular(pose, estimate, matches);
  // ORB-SLAM2's rule for RGB-D/stereo, its local mapping taken as always idle: a keyframe when the
  // frame tracks fewer than 75 % of the reference keyframe's points (40 % while there is one
  // keyframe), or when fewer than 100 close points are tracked and more than 70 close features
  // are not; never on 15 inliers or fewer. A static camera makes none, so a map that is lost early
  // is reset, as ORB-SLAM2's is.
  // The reference keyframe's points are ORB-SLAM2's nRefMatches, TrackedMapPoints(nMinObs): those
  // with 2 observations while the map has 2 keyframes or fewer, 3 after. An RGB-D/stereo keyframe
  // counts 2 for a point it sees with depth, so with the newest keyframe as the reference that is
  // every point it observes, then only those it tracked from earlier keyframes (a point it made
  // has only its own observation, 2 < 3). Stereo, by default, keeps every point: its references
  // rank masks closer so (options.h).
  const Keyframe& newest = map_.Newest();
  const double observed = newest.tracked + static_cast<double>(newest.points.size());
  const bool min_observations =
      mode_ == SensorMode::kStereo ? options_.ref_min_observations_stereo : options_.ref_min_observations;
  const double ref = min_observations && keyframes_made_ > 2 ? newest.tracked : observed;
  const double ratio = keyframes_made_ < 2 ? 0.4 : 0.75;
  last_decision_ = {frame.id, static_cast<int>(ref), 0, 0};
  bool need_close = false;
  if (options_.th_depth > 0) {
    const std::vector<uint8_t>& matched = InlierFeatures(frame, estimate, matches);
    int tracked_close = 0, untracked_close = 0;
    for (uint32_t i : frame.selected) {
      const float z = frame.features->depth[i];
      if (z > 0 && z < camera_.close_depth) (matched[i] ? tracked_close : untracked_close)++;
    }
    need_close = tracked_close < 100 && untracked_close > 70;
    last_decision_.tracked_close = tracked_close;
    last_decision_.untracked_close = untracked_close;
  }
  return (estimate.inliers < ratio * ref || need_close) && estimate.inliers > 15;
}

// Monocular: when fewer of the newest keyframe's points match, or every so many frames, and only
// with parallax (its new points are triangulated) unless tracking is starving.
bool LocalMapping::NeedNewKeyFrameMonocular(const Eigen::Isometry3d& pose, const PnpResult& estimate,
                                            const std::vector<Match>& matches) const {
  int newest_matches = 0;
  for (size_t k = 0; k < matches.size(); ++k) {
    if (estimate.inlier[k] && matches[k].in_newest) ++newest_matches;
  }
  const auto newest_points = static_cast<double>(map_.Newest().points.size());
  const bool starving = estimate.inliers < 3 * options_.min_tracking_inliers;
  if (!starving && Baseline(map_.Newest(), pose) < kMonoMinBaseline) return false;
  return frames_since_keyframe_ >= options_.max_frames_between_keyframes ||
         newest_matches < options_.keyframe_match_ratio * newest_points || starving;
}

// Per feature of the frame's pool: 1 if it is an inlier match of the estimate. One buffer for
// the run: this is on every tracked frame's path.
const std::vector<uint8_t>& LocalMapping::InlierFeatures(const Frame& frame, const PnpResult& estimate,
                                                         const std::vector<Match>& matches) {
  inlier_features_.assign(frame.features->count, 0);
  for (size_t k = 0; k < matches.size(); ++k) {
    if (estimate.inlier[k]) inlier_features_[matches[k].feature] = 1;
  }
  return inlier_features_;
}

void LocalMapping::InsertKeyFrame(Frame& frame, const Eigen::Isometry3d& pose, const PnpResult& estimate,
                                  const std::vector<Match>& matches) {
  const std::vector<uint8_t>& matched = InlierFeatures(frame, estimate, matches);
  for (size_t k = 0; k < matches.size(); ++k) {
    if (estimate.inlier[k]) matches[k].point->last_seen = next_keyframe_id_;
  }
  Keyframe keyframe = NewKeyFrame(frame.id, pose);
  const bool adjust = options_.LocalBundleAdjustment(mode_);
  for (size_t k = 0; adjust && k < matches.size(); ++k) {
    int maker = 0;
    uint32_t index = 0;
    if (!estimate.inlier[k] || !map_.Locate(matches[k].point, maker, index)) continue;
    keyframe.observations.push_back(
        ObserveFeature(maker, index, *frame.features, matches[k].feature, camera_.bf));
  }
  if (mode_ == SensorMode::kMono) {
    CreateNewMapPointsMonocular(frame, pose, matched, keyframe);
    keyframe.features = frame.Views(matched);
  } else {
    std::vector<uint8_t> mapped = matched;
    CreateClosePoints(frame, pose, mapped, keyframe);
    if (options_.far_points && options_.th_depth > 0) {
      CreateNewMapPoints(frame, pose, mapped, keyframe);
      keyframe.features = UnmappedWithDepth(frame, mapped);
    }
  }
  keyframe.tracked = estimate.inliers;
  AddKeyFrame(std::move(keyframe));
  if (!adjust) return;
  LocalBundleAdjustment(map_, camera_, LocalBundleAdjustmentOptions{});
  for (const Keyframe& k : map_.Keyframes()) SetKeyframePose(k);
}

void LocalMapping::SetKeyframePose(const Keyframe& keyframe) {
  const auto id = static_cast<size_t>(keyframe.id);
  if (keyframe_poses_.size() <= id) keyframe_poses_.resize(id + 1);
  keyframe_poses_[id] = keyframe.world_to_camera;
}

// An RGB-D/stereo keyframe's new points (ORB-SLAM2's Tracking::CreateNewKeyFrame): of its
// unmatched features with depth, nearest first, until they are farther than ThDepth and more than
// 100 (every one of them without th_depth); with close_points_count_tracked the 100 count the
// features it tracks too, as ORB-SLAM2's nPoints does.
void LocalMapping::CreateClosePoints(const Frame& frame, const Eigen::Isometry3d& pose,
                                     std::vector<uint8_t>& mapped, Keyframe& keyframe) const {
  const bool count_tracked = options_.close_points_count_tracked;
  std::vector<std::pair<float, uint32_t>> by_depth;
  for (uint32_t i : frame.selected) {
    const float depth = frame.features->depth[i];
    if ((count_tracked || !mapped[i]) && depth > 0) by_depth.emplace_back(depth, i);
  }
  if (options_.th_depth > 0) std::sort(by_depth.begin(), by_depth.end());
  const Eigen::Isometry3d camera_to_world = pose.inverse();
  const bool observe = options_.LocalBundleAdjustment(mode_);
  for (size_t k = 0; k < by_depth.size(); ++k) {
    if (by_depth[k].first > camera_.close_depth && k >= 100) break;
    const uint32_t i = by_depth[k].second;
    if (mapped[i]) continue;  // tracked: counted among the 100, not made again
    AddOwnPoint(keyframe, *frame.features, i, camera_to_world * frame.Unproject(i, camera_), observe,
                camera_.bf);
    mapped[i] = 1;
  }
}

// ORB-SLAM2's CreateNewMapPoints for RGB-D/stereo: a feature the keyframe left unmapped (a far
// one) becomes a point, from its depth, when one of the 10 newest local keyframes at least a
// baseline away saw it too: an unmapped feature with depth there that projects onto it, and onto
// which it projects back, within ORB-SLAM2's 95 % reprojection bound, with the same descriptor.
// Far points thus enter the map once the camera has moved, not on every keyframe.
void LocalMapping::CreateNewMapPoints(Frame& frame, const Eigen::Isometry3d& pose, std::vector<uint8_t>& mapped,
                                      Keyframe& keyframe) {
  // Indexed again: a frame tracked by relocalisation was never indexed.
  frame.AssignFeaturesToGrid(camera_);
  const Eigen::Isometry3d camera_to_world = pose.inverse();
  const double baseline = camera_.bf / camera_.pinhole.fx;
  const bool observe = options_.LocalBundleAdjustment(mode_);
  int neighbours = 0;
  auto& keyframes = map_.Keyframes();
  for (auto it = keyframes.rbegin(); it != keyframes.rend() && neighbours < 10; ++it) {
    if (it->features.empty() || Baseline(*it, pose) < baseline) continue;
    ++neighbours;
    const Eigen::Isometry3d neighbour_to_camera = pose * it->world_to_camera.inverse();
    for (KeyframeFeature& seen : it->features) {
      if (seen.mapped || seen.depth <= 0) continue;
      const std::optional<uint32_t> i = SearchForFarPoint(frame, seen, neighbour_to_camera, mapped);
      if (!i) continue;
      const Eigen::Vector3d world = camera_to_world * frame.Unproject(*i, camera_);
      const Eigen::Vector3d back = it->world_to_camera * world;
      if (back.z() < 0.05 ||
          (camera_.pinhole.Project(back) - seen.pixel).squaredNorm() > camera_.ReprojectionBound2(seen.octave)) {
        continue;
      }
      seen.mapped = true;
      mapped[*i] = 1;
      const size_t index = AddOwnPoint(keyframe, *frame.features, *i, world, observe, camera_.bf);
      keyframe.points[index].tracked_frame = -1;  // made by local mapping: not the frame's
      if (observe) {  // the partner keyframe observes it too
        it->observations.push_back(
            Observe(keyframe.id, index, seen.pixel, seen.depth, seen.octave, camera_.bf));
      }
    }
  }
}

// The frame's unmapped feature with depth that matches a neighbour keyframe's feature `seen`,
// projected from its depth (Hamming <= 50, ratio 0.6).
std::optional<uint32_t> LocalMapping::SearchForFarPoint(const Frame& frame, const KeyframeFeature& seen,
                                                        const Eigen::Isometry3d& neighbour_to_camera,
                                                        const std::vector<uint8_t>& mapped) const {
  const Eigen::Vector3d p = neighbour_to_camera * camera_.Unproject(seen.pixel.x(), seen.pixel.y(), seen.depth);
  if (p.z() < 0.05) return std::nullopt;
  const BestTwoMatches match =
      SearchInArea(frame, camera_.pinhole.Project(p), std::sqrt(camera_.ReprojectionBound2(seen.octave)), seen.octave,
                   seen.descriptor.data(), [&](uint32_t i) { return mapped[i] || frame.features->depth[i] <= 0; });
  if (!match.Accept(kOrbThLow, 0.6)) return std::nullopt;
  return match.index;
}

// ORB-SLAM2's CreateNewMapPoints for monocular: the keyframe's features that observe no map point,
// matched with those of the newest earlier keyframe far enough away for a useful parallax, and
// triangulated. Departs: one partner keyframe, not the 20 best covisible ones.
void LocalMapping::CreateNewMapPointsMonocular(const Frame& frame, const Eigen::Isometry3d& pose,
                                               const std::vector<uint8_t>& matched, Keyframe& keyframe) const {
  const Keyframe* partner = nullptr;
  for (auto it = map_.Keyframes().rbegin(); it != map_.Keyframes().rend(); ++it) {
    partner = &*it;
    if (Baseline(*it, pose) >= kMonoMinBaseline) break;
  }
  if (!partner) return;
  for (auto [v, i] : matcher_.SearchByDescriptor(frame, partner->features, &matched)) {
    Eigen::Vector3d x;
    if (Triangulate(camera_.pinhole, partner->world_to_camera, pose, partner->features[v].pixel,
                    {frame.features->x[i], frame.features->y[i]}, x)) {
      keyframe.points.push_back(NewMapPoint(keyframe, *frame.features, i, x));
    }
  }
}

}  // namespace maskfarm
