#include "orbvo/initialization.h"

#include "orbvo/orbslam2_keypoints.h"
#include "orbvo/pnp_ransac.h"
#include "orbvo/triangulation.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <utility>

namespace maskfarm {

namespace {

// The median of `values` (the upper one of an even count), reordering them.
double MedianOf(std::vector<double>& values) {
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

}  // namespace

bool HasEnoughForMap(const Frame& frame, const OrbvoOptions& options, SensorMode mode) {
  if (mode == SensorMode::kMono) return static_cast<int>(frame.selected.size()) >= 2 * options.mono_init_min_points;
  const int min_keypoints = mode == SensorMode::kRgbd ? options.min_init_keypoints : options.min_init_keypoints_stereo;
  if (min_keypoints > 0) {
    // ORB-SLAM2's StereoInitialization: more than 500 keypoints, as its extractor would give them.
    if (OrbSlam2Keypoints(*frame.features, frame.applied_classes, options.features) <= min_keypoints) return false;
  } else if (static_cast<int>(frame.selected.size()) < options.min_init_features) {
    return false;
  }
  int with_depth = 0;
  for (uint32_t i : frame.selected) with_depth += frame.features->depth[i] > 0 ? 1 : 0;
  return with_depth >= options.min_map_features;
}

bool CreateInitialMapWithDepth(const Frame& frame, const CameraModel& camera, const OrbvoOptions& options,
                               SensorMode mode, const Eigen::Isometry3d& world_to_camera, LocalMapping& mapping) {
  if (!HasEnoughForMap(frame, options, mode)) return false;
  Keyframe keyframe = mapping.NewKeyFrame(frame.id, world_to_camera);
  const Eigen::Isometry3d camera_to_world = world_to_camera.inverse();
  for (uint32_t i : frame.selected) {
    if (frame.features->depth[i] > 0) {
      AddOwnPoint(keyframe, *frame.features, i, camera_to_world * frame.Unproject(i, camera),
                  options.LocalBundleAdjustment(mode), camera.bf);
    }
  }
  mapping.AddKeyFrame(std::move(keyframe));
  return true;
}

std::optional<MonocularMap> MonocularInitializer::Initialize(const Frame& frame, const Eigen::Isometry3d& world_to_camera,
                                                             LocalMapping& mapping) {
  if (reference_.empty()) {
    if (static_cast<int>(frame.selected.size()) < 2 * options_.mono_init_min_points) return std::nullopt;
    reference_ = frame.Views(std::vector<uint8_t>(frame.features->count, 0));
    reference_frame_ = frame.id;
    return std::nullopt;
  }
  const std::vector<ViewMatch> pairs = matcher_.SearchByDescriptor(frame, reference_, nullptr);
  if (static_cast<int>(pairs.size()) < options_.mono_init_min_points) {
    reference_.clear();  // the view changed too much: start over from this frame
    return Initialize(frame, world_to_camera, mapping);
  }
  std::vector<double> flow;
  std::vector<cv::Point2d> a, b;
  for (auto [v, i] : pairs) {
    a.emplace_back(reference_[v].pixel.x(), reference_[v].pixel.y());
    b.emplace_back(frame.features->x[i], frame.features->y[i]);
    flow.push_back(cv::norm(a.back() - b.back()));
  }
  if (MedianOf(flow) < options_.mono_init_parallax_px) return std::nullopt;
  Eigen::Isometry3d second;  // reference camera -> current camera
  cv::Mat inliers;
  if (!FindRelativePose(a, b, second, inliers)) return std::nullopt;
  std::vector<Eigen::Vector3d> points;
  std::vector<uint32_t> owners;
  for (size_t k = 0; k < pairs.size(); ++k) {
    if (!inliers.at<uint8_t>(static_cast<int>(k))) continue;
    Eigen::Vector3d x;
    if (Triangulate(camera_.pinhole, Eigen::Isometry3d::Identity(), second, reference_[pairs[k].first].pixel,
                    {frame.features->x[pairs[k].second], frame.features->y[pairs[k].second]}, x)) {
      points.push_back(x);
      owners.push_back(pairs[k].second);
    }
  }
  if (static_cast<int>(points.size()) < options_.mono_init_min_points) return std::nullopt;
  return CreateInitialMapMonocular(frame, world_to_camera, second, points, owners, mapping);
}

// The current camera's pose in the reference camera's frame from the essential matrix, and which
// of the pairs agree with it.
bool MonocularInitializer::FindRelativePose(const std::vector<cv::Point2d>& reference,
                                            const std::vector<cv::Point2d>& current, Eigen::Isometry3d& second,
                                            cv::Mat& inliers) const {
  const PinholeIntrinsics& c = camera_.pinhole;
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Mat e = cv::findEssentialMat(reference, current, K, cv::RANSAC, 0.999, 1.0, inliers);
  if (e.rows != 3) return false;
  cv::Mat r, t;
  cv::recoverPose(e, reference, current, K, r, t, inliers);
  second = PoseFromRotationTranslation(r, t);
  return true;
}

// The two keyframes, the map scaled to a median depth of 1 (ORB-SLAM2's CreateInitialMapMonocular,
// without its global bundle adjustment).
MonocularMap MonocularInitializer::CreateInitialMapMonocular(const Frame& frame, const Eigen::Isometry3d& reference_pose,
                                                             Eigen::Isometry3d second,
                                                             const std::vector<Eigen::Vector3d>& points,
                                                             const std::vector<uint32_t>& owners,
                                                             LocalMapping& mapping) {
  std::vector<double> depths;
  for (const auto& x : points) depths.push_back(x.z());
  const double scale = 1.0 / MedianOf(depths);
  second.translation() *= scale;
  Keyframe first_keyframe = mapping.NewKeyFrame(reference_frame_, reference_pose);
  first_keyframe.features = std::move(reference_);
  Keyframe keyframe = mapping.NewKeyFrame(frame.id, second * reference_pose);
  const Eigen::Isometry3d reference_to_world = reference_pose.inverse();
  std::vector<uint8_t> matched(frame.features->count, 0);
  for (size_t k = 0; k < points.size(); ++k) {
    keyframe.points.push_back(NewMapPoint(keyframe, *frame.features, owners[k], reference_to_world * (scale * points[k])));
    matched[owners[k]] = 1;
  }
  keyframe.features = frame.Views(matched);
  const MonocularMap map{reference_frame_, reference_pose, keyframe.world_to_camera};
  mapping.AddKeyFrame(std::move(first_keyframe));
  mapping.AddKeyFrame(std::move(keyframe));
  reference_.clear();
  return map;
}

}  // namespace maskfarm
