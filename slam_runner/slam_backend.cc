#include "slam_runner/slam_backend.h"

namespace maskfarm {

Trajectory RunTrajectory(const Sequence& sequence, const RunResult& run) {
  Trajectory trajectory;
  for (size_t f = 0; f < run.frames.size(); ++f) {
    if (!run.frames[f].tracked) continue;
    const Eigen::Isometry3d& pose = run.frames[f].camera_to_world;
    trajectory.Add(sequence.frames[f].stamp, pose.translation(), Eigen::Quaterniond(pose.linear()));
  }
  return trajectory;
}

}  // namespace maskfarm
