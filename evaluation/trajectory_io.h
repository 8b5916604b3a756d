#pragma once
// Readers and writer of trajectory files. Every reader throws std::runtime_error whose message
// starts with "FILE:LINE:" (or "FILE:" for whole-file problems) and says what is wrong.

#include "evaluation/trajectory.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace maskfarm {

// A file that is readable but holds no pose at all. For ground truth that is an error; for an
// estimate it can be a legitimate result (a SLAM that never tracked), so callers may catch it.
class EmptyTrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// TUM: `timestamp tx ty tz qx qy qz qw` per line; '#' comments and blank lines are skipped, and
// so are header lines without '#' before the first pose (real files have them). Stamps must be
// increasing; equal stamps are handled as `duplicates` says (kept ones are reported in warnings).
Trajectory ReadTumTrajectory(const std::string& path,
                             DuplicateStamps duplicates = DuplicateStamps::kError);

// KITTI odometry poses: 12 numbers per line, the 3x4 [R | t] row-major. With `times_path` (one
// stamp per line, as KITTI's times.txt) the poses get those stamps; the counts must match.
Trajectory ReadKittiTrajectory(const std::string& path, const std::string& times_path = "");

// EuRoC ground truth CSV (state_groundtruth_estimate0/data.csv): nanosecond stamp, position,
// quaternion w x y z, then velocities and biases (ignored).
Trajectory ReadEurocTrajectory(const std::string& path,
                               DuplicateStamps duplicates = DuplicateStamps::kError);

// Dispatch on the format; `times_path` is used by KITTI only.
Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format,
                          const std::string& times_path = "",
                          DuplicateStamps duplicates = DuplicateStamps::kError);

// Writes TUM format with full double precision for stamps (%.6f) and poses (%.9g).
void WriteTumTrajectory(const std::string& path, const Trajectory& trajectory);

// Frame stamps of a sequence from its frame list: TUM's rgb.txt (`timestamp filename`) or KITTI's
// times.txt (`timestamp`). Same comment and header rules as TUM trajectories.
std::vector<double> ReadFrameStamps(const std::string& path);

// Stamps from a plain times file (KITTI times.txt, one number per line).
std::vector<double> ReadTimesFile(const std::string& path);

}  // namespace maskfarm
