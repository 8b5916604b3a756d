// KITTI odometry: sequences/NN/{image_0,image_1,times.txt,calib.txt}, poses/NN.txt.
#include "dataset/sequence_reader.h"

#include "core/image_file.h"
#include "evaluation/trajectory_io.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

// "P0: 12 numbers" lines of calib.txt.
std::vector<double> ReadProjection(const fs::path& calib, const std::string& key) {
  std::ifstream in(calib);
  if (!in) throw std::runtime_error(calib.string() + ": calibration missing");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) != 0) continue;
    std::istringstream tokens(line.substr(key.size() + 1));
    std::vector<double> p;
    double v;
    while (tokens >> v) p.push_back(v);
    if (p.size() != 12) {
      throw std::runtime_error(calib.string() + ": " + key + " needs 12 numbers, has " +
                               std::to_string(p.size()));
    }
    return p;
  }
  throw std::runtime_error(calib.string() + ": no " + key + " line");
}

std::string FramePath(const fs::path& folder, size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.png", index);
  return (folder / name).string();
}

}  // namespace

Sequence ReadKittiSequence(const std::string& directory) {
  const fs::path dir = fs::absolute(directory).lexically_normal();
  Sequence sequence;
  sequence.root = dir.string();
  sequence.name = dir.filename().string();
  sequence.layout = SequenceLayout::kKitti;
  const std::vector<double> stamps = ReadTimesFile((dir / "times.txt").string());
  const bool stereo = fs::is_directory(dir / "image_1");
  std::vector<std::string> stems;
  for (size_t i = 0; i < stamps.size(); ++i) {
    SequenceFrame frame;
    frame.stamp = stamps[i];
    frame.line = static_cast<int>(i) + 1;
    frame.image = FramePath(dir / "image_0", i);
    if (!fs::exists(frame.image)) throw std::runtime_error(frame.image + ": missing image");
    if (stereo) {
      frame.right = FramePath(dir / "image_1", i);
      if (!fs::exists(frame.right)) throw std::runtime_error(frame.right + ": missing image");
    }
    sequence.frames.push_back(frame);
    stems.push_back(fs::path(frame.image).stem().string());
  }
  sequence.frames_listed = sequence.Frames();
  const std::vector<double> p0 = ReadProjection(dir / "calib.txt", "P0");
  sequence.calibration_source = (dir / "calib.txt").string();
  sequence.calibration_keys = stereo ? std::vector<std::string>{"P0", "P1"} : std::vector<std::string>{"P0"};
  Calibration& c = sequence.calibration;
  c.fx = p0[0], c.cx = p0[2], c.fy = p0[5], c.cy = p0[6];
  if (stereo) c.baseline = -ReadProjection(dir / "calib.txt", "P1")[3] / p0[0];
  const cv::Mat first = ReadImageFile(sequence.frames.front().image, cv::IMREAD_UNCHANGED);
  if (first.empty()) throw std::runtime_error(sequence.frames.front().image + ": unreadable image");
  c.width = first.cols;
  c.height = first.rows;
  sequence.default_mode = stereo ? SensorMode::kStereo : SensorMode::kMono;
  for (const fs::path& candidate : {dir / "poses" / (sequence.name + ".txt"),
                                    dir.parent_path() / "poses" / (sequence.name + ".txt"),
                                    dir.parent_path().parent_path() / "poses" /
                                        (sequence.name + ".txt")}) {
    if (fs::exists(candidate)) {
      sequence.groundtruth = candidate.lexically_normal().string();
      sequence.groundtruth_format = TrajectoryFormat::kKitti;
      sequence.groundtruth_times = (dir / "times.txt").string();
      break;
    }
  }
  AttachSemanticMasks(sequence, stems);
  return sequence;
}

}  // namespace maskfarm
