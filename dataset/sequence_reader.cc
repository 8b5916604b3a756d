#include "dataset/sequence_reader.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <filesystem>
#include <set>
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

bool IsHidden(const fs::path& path) { return path.filename().string().rfind('.', 0) == 0; }

namespace {

bool IsSequence(const fs::path& dir) {
  try {
    DetectLayout(dir.string());
    return true;
  } catch (const std::runtime_error&) {
    return false;
  }
}

// The folders in `dir`: real ones first, then links, each by name, so that a folder reached
// both ways is found under its real name, the same on every file system.
std::vector<fs::path> SubFolders(const fs::path& dir) {
  std::error_code error;
  std::vector<fs::path> real, links;
  for (const auto& entry : fs::directory_iterator(dir, fs::directory_options::skip_permission_denied, error)) {
    if (!entry.is_directory(error)) continue;  // a broken link or a loop is not a folder either
    (entry.is_symlink(error) ? links : real).push_back(entry.path());
  }
  std::sort(real.begin(), real.end());
  std::sort(links.begin(), links.end());
  real.insert(real.end(), links.begin(), links.end());
  return real;
}

// The folders below `root` that are sequences, two levels deep. Each real folder is visited once,
// so links (to a parent, in a loop, or a second name for a sequence) neither break the scan nor
// find a sequence twice; hidden folders are no sequences.
std::vector<fs::path> SequenceFolders(const fs::path& root, std::vector<std::string>& warnings) {
  std::error_code error;
  std::set<fs::path> visited = {fs::canonical(root, error)};
  std::vector<fs::path> found;
  std::vector<std::pair<fs::path, int>> pending = {{root, 0}};
  while (!pending.empty()) {
    const auto [dir, depth] = pending.back();
    pending.pop_back();
    for (const fs::path& path : SubFolders(dir)) {
      if (IsHidden(path)) {
        warnings.push_back(path.string() + ": hidden folder skipped");
        continue;
      }
      const fs::path real = fs::canonical(path, error);
      if (error) {
        warnings.push_back(path.string() + ": unreadable link skipped: " + error.message());
        continue;
      }
      if (!visited.insert(real).second) {
        warnings.push_back(path.string() + ": a second name of " + real.string() + ", skipped");
        continue;
      }
      if (IsSequence(path)) {
        found.push_back(path);
      } else if (depth == 0) {
        pending.emplace_back(path, 1);
      }
    }
  }
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace

DatasetScan ScanDataset(const std::string& dataset) {
  const fs::path root = fs::absolute(dataset).lexically_normal();
  if (!fs::is_directory(root)) throw std::runtime_error(dataset + ": no such dataset folder");
  DatasetScan scan;
  const bool single = IsSequence(root);
  const std::vector<fs::path> folders = single ? std::vector<fs::path>{root} : SequenceFolders(root, scan.warnings);
  if (folders.empty()) throw std::runtime_error(dataset + ": no sequence found in this folder");
  for (const fs::path& folder : folders) {
    // Named by its path below the dataset folder, so that two folders seq01 in 2023/ and 2024/
    // are two sequences.
    const std::string name = single ? folder.filename().string() : folder.lexically_relative(root).generic_string();
    try {
      Sequence sequence = ReadSequence(folder.string());
      sequence.name = name;
      scan.sequences.push_back(std::move(sequence));
    } catch (const std::exception& e) {
      scan.unreadable.push_back({name, folder.string(), e.what()});
    }
  }
  return scan;
}

std::vector<Sequence> FindSequences(const std::string& dataset) {
  DatasetScan scan = ScanDataset(dataset);
  if (!scan.unreadable.empty()) throw std::runtime_error(scan.unreadable.front().error);
  return std::move(scan.sequences);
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
