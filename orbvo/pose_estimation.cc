#include "orbvo/pose_estimation.h"

#include "orbvo/pose_optimization.h"

namespace maskfarm {

PoseEstimator::PoseEstimator(const CameraModel& camera, bool mono, uint64_t seed)
    : camera_(camera), mono_(mono), rng_(seed * 0x9e3779b97f4a7c15ULL + 0x2545f4914f6cdd1dULL) {}

void PoseEstimator::Correspond(const Frame& frame, const std::vector<Match>& matches) {
  const FrameFeatures& f = *frame.features;
  correspondences_.Clear();
  correspondences_.bf = camera_.bf;
  for (const Match& m : matches) {
    correspondences_.world.push_back(m.point->position);
    correspondences_.pixel.emplace_back(f.x[m.feature], f.y[m.feature]);
    const float z = f.depth[m.feature];
    correspondences_.disparity.push_back(!mono_ && z > 0 ? camera_.bf / z : -1.0);
    const int octave = f.octave[m.feature];
    correspondences_.scale2.push_back(camera_.scale2[octave]);
    correspondences_.information.push_back(camera_.information[octave]);
    correspondences_.sqrt_information.push_back(camera_.sqrt_information[octave]);
  }
}

bool PoseEstimator::Ransac(const Frame& frame, const std::vector<Match>& matches, const PnpOptions& pnp,
                           int min_inliers, PnpResult& estimate) {
  if (static_cast<int>(matches.size()) < min_inliers) return false;
  Correspond(frame, matches);
  estimate = SolvePnpRansac(correspondences_, camera_.pinhole, pnp, rng_);
  return estimate.ok && estimate.inliers >= min_inliers;
}

bool PoseEstimator::PoseOptimization(const Frame& frame, const std::vector<Match>& matches,
                                     const Eigen::Isometry3d& from, const PnpOptions& pnp, int min_inliers,
                                     PnpResult& estimate) {
  if (static_cast<int>(matches.size()) < min_inliers) return false;
  Correspond(frame, matches);
  estimate = PnpResult{};
  estimate.world_to_camera = from;
  estimate.inlier.assign(matches.size(), 1);
  if (pnp.orbslam2_pose_optimization) {
    OptimizePose(correspondences_, camera_.pinhole, pnp, estimate);
  } else {
    RefinePose(correspondences_, camera_.pinhole, pnp, estimate);
  }
  estimate.ok = estimate.inliers >= min_inliers;
  return estimate.ok;
}

}  // namespace maskfarm
