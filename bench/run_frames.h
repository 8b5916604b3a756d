#pragma once
// A run's poses frame by frame, for looking at where two SLAMs part (bench/proxy_fidelity and
// bench/orbslam2_scores write them with --trajectories; bench/compare_runs.py reads them): one
// line per sequence frame, `frame tracked tx ty tz`, the position 0 0 0 on frames not tracked.
#include "core/run_result.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace maskfarm {

// DIR/<sequence>/<mask>-<seed><extension>, the layout both benches and compare_runs.py share; its
// folder is made.
inline std::filesystem::path RunFile(const std::string& dir, const std::string& sequence, const std::string& mask,
                                     uint64_t seed, const std::string& extension) {
  const std::filesystem::path path =
      std::filesystem::path(dir) / sequence / (mask + "-" + std::to_string(seed) + extension);
  std::filesystem::create_directories(path.parent_path());
  return path;
}

// Writes the run's poses to RunFile(dir, sequence, mask, seed, ".txt").
inline void WriteRunFrames(const std::string& dir, const std::string& sequence, const std::string& mask,
                           uint64_t seed, const RunResult& run) {
  std::ofstream out(RunFile(dir, sequence, mask, seed, ".txt"));
  for (size_t i = 0; i < run.frames.size(); ++i) {
    const Eigen::Vector3d t = run.frames[i].tracked ? Eigen::Vector3d(run.frames[i].camera_to_world.translation())
                                                    : Eigen::Vector3d::Zero();
    out << i << ' ' << (run.frames[i].tracked ? 1 : 0) << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << '\n';
  }
}

}  // namespace maskfarm
