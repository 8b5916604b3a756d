#include "dataset/sequence_reader.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

SequenceLayout DetectLayout(const std::string& directory) {
  const fs::path dir(directory);
  if (!fs::is_directory(dir)) throw std::runtime_error(directory + ": not a directory");
  if (fs::exists(dir / "rgb.txt")) {
    return fs::exists(dir / "oracle.txt") || fs::exists(dir / "synth.json")
               ? SequenceLayout::kSynthetic
               : SequenceLayout::kTum;
  }
  if (fs::exists(dir / "times.txt") && fs::is_directory(dir / "image_0")) {
    return SequenceLayout::kKitti;
  }
  if (fs::exists(dir / "mav0" / "cam0" / "data.csv")) return SequenceLayout::kEuroc;
  throw std::runtime_error(directory +
                           ": not a sequence (no rgb.txt, times.txt with image_0/, or mav0/)");
}

Sequence ReadSequence(const std::string& directory) {
  const SequenceLayout layout = DetectLayout(directory);
  switch (layout) {
    case SequenceLayout::kTum:
    case SequenceLayout::kSynthetic: return ReadTumSequence(directory, layout);
    case SequenceLayout::kKitti: return ReadKittiSequence(directory);
    case SequenceLayout::kEuroc: return ReadEurocSequence(directory);
  }
  throw std::runtime_error(directory + ": unknown layout");
}

namespace {

bool IsSequence(const fs::path& dir) {
  try {
    DetectLayout(dir.string());
    return true;
  } catch (const std::runtime_error&) {
    return false;
  }
}

}  // namespace

std::vector<Sequence> FindSequences(const std::string& dataset) {
  const fs::path root(dataset);
  if (!fs::is_directory(root)) throw std::runtime_error(dataset + ": no such dataset folder");
  if (IsSequence(root)) return {ReadSequence(dataset)};
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    if (IsSequence(entry.path())) {
      found.push_back(entry.path());
      continue;
    }
    for (const auto& inner : fs::directory_iterator(entry.path())) {
      if (inner.is_directory() && IsSequence(inner.path())) found.push_back(inner.path());
    }
  }
  if (found.empty()) throw std::runtime_error(dataset + ": no sequence found in this folder");
  std::sort(found.begin(), found.end());
  std::vector<Sequence> sequences;
  for (const auto& path : found) sequences.push_back(ReadSequence(path.string()));
  return sequences;
}

Trajectory ReadGroundTruth(const Sequence& sequence) {
  if (sequence.groundtruth.empty()) {
    throw std::runtime_error(sequence.root + ": the sequence has no ground truth");
  }
  Trajectory trajectory = ReadTrajectory(sequence.groundtruth, sequence.groundtruth_format,
                                         sequence.groundtruth_times, DuplicateStamps::kKeepLast);
  if (sequence.groundtruth_to_camera) {
    // world <- camera = (world <- body)(body <- camera).
    const Eigen::Isometry3d& body_to_camera = *sequence.groundtruth_to_camera;
    for (size_t i = 0; i < trajectory.Size(); ++i) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = trajectory.orientations[i].toRotationMatrix();
      pose.translation() = trajectory.positions[i];
      const Eigen::Isometry3d camera = pose * body_to_camera;
      trajectory.positions[i] = camera.translation();
      trajectory.orientations[i] = Eigen::Quaterniond(camera.linear());
    }
  }
  return trajectory;
}

}  // namespace maskfarm
