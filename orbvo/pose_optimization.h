#pragma once
// ORB-SLAM2's Optimizer::PoseOptimization, the motion-only refinement of tracking, with g2o's
// Levenberg-Marquardt as ORB-SLAM2 configures it (PnpOptions::orbslam2_pose_optimization;
// docs/orbvo.md, "ORB-SLAM2's PoseOptimization").

#include "orbvo/camera.h"
#include "orbvo/pnp_ransac.h"

namespace maskfarm {

// ORB-SLAM2's Optimizer::PoseOptimization step for step, from result.world_to_camera over every
// observation: four rounds of g2o's Levenberg-Marquardt (10 iterations each), each from that same
// starting pose, on the observations the previous round kept (chi2 <= 5.991, or 7.815 with depth,
// ORB-SLAM2's gates; an observation dropped may come back); a Huber kernel with the gates' square
// roots, none in the last round; ORB-SLAM2's stereo error (the right image's u). Sets the pose, the
// inlier flags and count. Departs: a round also ends at a step under options.refine_tolerance.
void OptimizePose(const PnpCorrespondences& data, const PinholeIntrinsics& camera, const PnpOptions& options,
                  PnpResult& result);

}  // namespace maskfarm
