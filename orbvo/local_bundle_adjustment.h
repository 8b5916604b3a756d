#pragma once
// ORB-SLAM2's Optimizer::LocalBundleAdjustment for RGB-D/stereo, run after a keyframe is added:
// the poses of the newest keyframes and every point they observe, fitted to all the map's
// observations of those points (the other keyframes that observe them held fixed), with ORB-SLAM2's
// schedule: 5 Levenberg-Marquardt iterations under a Huber kernel (the gates' square roots), the
// observations over the gate (chi-square 7.815 with depth, 5.991 without, at the level's sigma)
// or behind the camera left out, 10 iterations more without the kernel, and then those still over
// it erased from their keyframes. Departs: the local keyframes are the newest ones of the map, not
// the current keyframe's covisible ones; a point whose observations are all erased stays (its
// maker owns it); Gauss-Newton steps solved densely on the poses after eliminating the points
// (the Schur complement), as g2o's Levenberg-Marquardt with its damping, not g2o's solver.

#include "orbvo/camera.h"
#include "orbvo/local_map.h"

namespace maskfarm {

struct LocalBundleAdjustmentOptions {
  int local_keyframes = 10;
  int first_iterations = 5;    // with the Huber kernel
  int second_iterations = 10;  // without, outliers left out
};

struct LocalBundleAdjustmentSummary {
  int keyframes = 0, fixed_keyframes = 0, points = 0, observations = 0;
  int erased = 0;  // observations over the gate after the second round, erased
  double initial_chi2 = 0, final_chi2 = 0;  // over the observations kept in the second round
};

LocalBundleAdjustmentSummary LocalBundleAdjustment(LocalMap& map, const CameraModel& camera,
                                                   const LocalBundleAdjustmentOptions& options);

}  // namespace maskfarm
