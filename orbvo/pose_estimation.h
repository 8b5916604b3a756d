#pragma once
// A frame's pose from its matches to map points: P3P-RANSAC (ORB-SLAM2's PnPsolver, which it runs
// only to relocalise) and refinement from a given pose without RANSAC (Optimizer::PoseOptimization).
// Observations with depth carry their disparity, as ORB-SLAM2's stereo edges do. The run's RANSAC
// draws come from its seed.

#include "orbvo/camera.h"
#include "orbvo/frame.h"
#include "orbvo/orb_matcher.h"
#include "orbvo/pnp_ransac.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace maskfarm {

class PoseEstimator {
 public:
  PoseEstimator(const CameraModel& camera, bool mono, uint64_t seed);

  // RANSAC over the matches, then refinement; false with fewer than min_inliers matches or inliers.
  bool Ransac(const Frame& frame, const std::vector<Match>& matches, const PnpOptions& pnp, int min_inliers,
              PnpResult& estimate);
  // Refinement from `from` over every match (no RANSAC); false with fewer than min_inliers matches or
  // inliers.
  bool PoseOptimization(const Frame& frame, const std::vector<Match>& matches, const Eigen::Isometry3d& from,
                        const PnpOptions& pnp, int min_inliers, PnpResult& estimate);

 private:
  void Correspond(const Frame& frame, const std::vector<Match>& matches);

  const CameraModel& camera_;
  const bool mono_;
  cv::RNG rng_;
  PnpCorrespondences correspondences_;  // one buffer for the run
};

}  // namespace maskfarm
