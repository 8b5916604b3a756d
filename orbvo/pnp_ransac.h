#pragma once
// Camera pose from 3-D map points and their 2-D observations: P3P inside RANSAC (ORB-SLAM2 uses
// EPnP inside RANSAC, PnPsolver, only to relocalise; orbvo also gives its first tracking stage
// one), then motion-only refinement (ORB-SLAM2's Optimizer::PoseOptimization: g2o's
// Levenberg-Marquardt with a Huber kernel, four rounds that drop outliers; here Gauss-Newton, two
// rounds; ORB-SLAM2's own is pose_optimization.h).

#include "orbvo/camera.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vector>

namespace maskfarm {

// Observations may carry a measured depth (RGB-D, stereo). As ORB-SLAM2 does, it enters as a
// third pixel-unit coordinate, the disparity bf / z of a virtual right camera (bf = fx * baseline):
// without it, a small sideways translation and a small rotation look alike in the image, and the
// pose wanders between them.
struct PnpCorrespondences {
  std::vector<Eigen::Vector3d> world;
  std::vector<Eigen::Vector2d> pixel;
  std::vector<double> disparity;  // bf / measured depth, or < 0 when the observation has no depth
  std::vector<double> scale2;     // (pyramid scale of the observation)^2: the error budget grows with it
  // 1 / scale2, the weight of its squared error in the refinement, and its square root, the weight
  // of a Jacobian row within the Huber threshold (from the camera's per-level tables).
  std::vector<double> information;
  std::vector<double> sqrt_information;
  double bf = 0.0;
  void Clear() {
    world.clear();
    pixel.clear();
    disparity.clear();
    scale2.clear();
    information.clear();
    sqrt_information.clear();
  }
  size_t Size() const { return world.size(); }
};

struct PnpOptions {
  int max_iterations = 100;
  double threshold_px = 2.5;  // inlier reprojection error at pyramid level 0
  double confidence = 0.995;  // stop sampling once an all-inlier sample is this likely
  int refine_iterations = 8;
  // A refinement round stops once an update moves the pose less than this (metres and radians
  // together: a micrometre, a microradian, far below any ATE; 1e-9 before 2026-12-17 cost two to
  // three more iterations of a reweighting that converges linearly, and changed no figure).
  double refine_tolerance = 1e-6;
  // The refinement without RANSAC (tracking's) is ORB-SLAM2's PoseOptimization (OptimizePose)
  // instead of RefinePose's two Gauss-Newton rounds (docs/orbvo.md, "ORB-SLAM2's PoseOptimization").
  bool orbslam2_pose_optimization = false;
};

struct PnpResult {
  bool ok = false;
  Eigen::Isometry3d world_to_camera = Eigen::Isometry3d::Identity();
  std::vector<uint8_t> inlier;
  int inliers = 0;
};

// The pose of OpenCV's 3x3 rotation matrix and 3x1 translation (both CV_64F).
Eigen::Isometry3d PoseFromRotationTranslation(const cv::Mat& r, const cv::Mat& t);

// RANSAC over minimal P3P samples drawn with `rng` (so the seed of a run sets the draws).
PnpResult SolvePnpRansac(const PnpCorrespondences& data, const PinholeIntrinsics& camera,
                         const PnpOptions& options, cv::RNG& rng);

// Motion-only refinement of `pose` on the given inliers; updates pose, inlier flags and count.
void RefinePose(const PnpCorrespondences& data, const PinholeIntrinsics& camera,
                const PnpOptions& options, PnpResult& result);

}  // namespace maskfarm
