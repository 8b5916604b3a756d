#pragma once
// The first keyframes of a map (ORB-SLAM2's Tracking::StereoInitialization and
// Tracking::MonocularInitialization with its Initializer and CreateInitialMapMonocular).
//   - RGB-D/stereo: one frame's features with depth become points, at the last known pose.
//   - Monocular: a reference frame, then the first frame with enough parallax; the essential
//     matrix gives the relative pose, and the map's scale is set so that the median depth is 1.
// Departs: RGB-D needs ORB-SLAM2's 500 keypoints counted as its extractor would give them
// (orbslam2_keypoints.h; min_init_keypoints), stereo min_init_features selected features (the kit's
// stereo takes blur-filled views, which that count does not model); a map starts at the last known pose, not
// the origin (kReinit); monocular initialisation takes OpenCV's essential matrix where ORB-SLAM2
// scores a homography against a fundamental matrix, and matches by descriptor over the whole frame.

#include "core/sensor_mode.h"
#include "orbvo/camera.h"
#include "orbvo/frame.h"
#include "orbvo/local_mapping.h"
#include "orbvo/options.h"
#include "orbvo/orb_matcher.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace maskfarm {

// Whether the frame has the features a new map needs with this sensor.
bool HasEnoughForMap(const Frame& frame, const OrbvoOptions& options, SensorMode mode);

// RGB-D/stereo: a map of one keyframe at `world_to_camera` from the frame's depth; false (and no
// map) when the frame has too few features.
bool CreateInitialMapWithDepth(const Frame& frame, const CameraModel& camera, const OrbvoOptions& options,
                               SensorMode mode, const Eigen::Isometry3d& world_to_camera, LocalMapping& mapping);

// The two keyframes of a monocular map, as tracking marks them.
struct MonocularMap {
  int reference_frame = 0;
  Eigen::Isometry3d reference_pose = Eigen::Isometry3d::Identity();  // world to camera
  Eigen::Isometry3d current_pose = Eigen::Isometry3d::Identity();
};

class MonocularInitializer {
 public:
  MonocularInitializer(const CameraModel& camera, const OrbvoOptions& options)
      : camera_(camera), options_(options), matcher_(camera, options) {}

  // Frame by frame until a map starts: the reference frame sits at `world_to_camera` (the last
  // known pose, identity at the start).
  std::optional<MonocularMap> Initialize(const Frame& frame, const Eigen::Isometry3d& world_to_camera,
                                         LocalMapping& mapping);
  void Clear() { reference_.clear(); }

 private:
  bool FindRelativePose(const std::vector<cv::Point2d>& reference, const std::vector<cv::Point2d>& current,
                        Eigen::Isometry3d& second, cv::Mat& inliers) const;
  MonocularMap CreateInitialMapMonocular(const Frame& frame, const Eigen::Isometry3d& reference_pose,
                                         Eigen::Isometry3d second, const std::vector<Eigen::Vector3d>& points,
                                         const std::vector<uint32_t>& owners, LocalMapping& mapping);

  const CameraModel& camera_;
  const OrbvoOptions& options_;
  OrbMatcher matcher_;
  std::vector<KeyframeFeature> reference_;
  int reference_frame_ = 0;
};

}  // namespace maskfarm
