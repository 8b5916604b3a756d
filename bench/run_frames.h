#pragma once
// A run's poses frame by frame, for looking at where two SLAMs part (bench/proxy_fidelity and
// bench/orbslam2_scores write them with --trajectories; bench/compare_runs.py reads them): one
// line per sequence frame, `frame tracked tx ty tz`, the position 0 0 0 on frames not tracked.
#include "core/run_result.h"

#include <filesystem>
#include <fstream>
#include <string>

namespace maskfarm {

inline void WriteRunFrames(const std::string& path, const RunResult& run) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path);
  for (size_t i = 0; i < run.frames.size(); ++i) {
    const Eigen::Vector3d t = run.frames[i].tracked ? Eigen::Vector3d(run.frames[i].camera_to_world.translation())
                                                    : Eigen::Vector3d::Zero();
    out << i << ' ' << (run.frames[i].tracked ? 1 : 0) << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << '\n';
  }
}

}  // namespace maskfarm
