#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace maskfarm {

// A camera trajectory: one pose (camera-to-world) per stamp. Stamps are seconds; a trajectory read
// without stamps (KITTI poses without a times file) numbers its poses 0, 1, 2, ...
struct Trajectory {
  std::vector<double> stamps;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Quaterniond> orientations;
  bool has_stamps = true;
  // What the reader tolerated and the user should know (one line each, naming file and line).
  std::vector<std::string> warnings;

  size_t Size() const { return positions.size(); }
  bool Empty() const { return positions.empty(); }
  void Add(double stamp, const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) {
    stamps.push_back(stamp);
    positions.push_back(position);
    orientations.push_back(orientation);
  }
};

enum class TrajectoryFormat { kTum, kKitti, kEuroc };

// What a reader does with two poses that carry the same stamp. Real ground-truth files have them
// (TUM fr2/desk has one), and the reference tools differ: evaluate_ate.py reads the file into a
// dict, so the later pose wins; evo keeps both and its nearest-stamp search always finds the first.
// What a reader does with poses that share a stamp: refuse the file, keep one of them (TUM's
// tools read a file into a dict keyed by stamp: the last wins), or keep them all (evo).
enum class DuplicateStamps { kError, kKeepFirst, kKeepLast, kKeepAll };

TrajectoryFormat ParseTrajectoryFormat(const std::string& name);  // "tum", "kitti", "euroc"
std::string FormatName(TrajectoryFormat format);

}  // namespace maskfarm
