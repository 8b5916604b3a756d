// EuRoC ASL: mav0/cam0/{data.csv,sensor.yaml,data/}, cam1, state_groundtruth_estimate0/data.csv.
#include "dataset/sequence_reader.h"

#include <Eigen/Geometry>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

// The numbers of a `key: [a, b, ...]` entry of a sensor.yaml (the list may span lines).
std::vector<double> YamlNumbers(const std::string& text, const std::string& key,
                                const fs::path& path) {
  const size_t at = text.find(key + ":");
  if (at == std::string::npos) throw std::runtime_error(path.string() + ": no '" + key + "'");
  const size_t open = text.find('[', at), close = text.find(']', at);
  if (open == std::string::npos || close == std::string::npos || close < open) {
    throw std::runtime_error(path.string() + ": '" + key + "' is not a [list]");
  }
  std::string list = text.substr(open + 1, close - open - 1);
  for (char& ch : list) {
    if (ch == ',' || ch == '\n') ch = ' ';
  }
  std::istringstream tokens(list);
  std::vector<double> values;
  double v;
  while (tokens >> v) values.push_back(v);
  return values;
}

Calibration ReadSensorYaml(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": calibration missing");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto intrinsics = YamlNumbers(text, "intrinsics", path);
  const auto resolution = YamlNumbers(text, "resolution", path);
  if (intrinsics.size() != 4 || resolution.size() != 2) {
    throw std::runtime_error(path.string() + ": intrinsics needs 4 and resolution 2 numbers");
  }
  Calibration c;
  c.fx = intrinsics[0], c.fy = intrinsics[1], c.cx = intrinsics[2], c.cy = intrinsics[3];
  c.width = static_cast<int>(resolution[0]);
  c.height = static_cast<int>(resolution[1]);
  c.distortion = YamlNumbers(text, "distortion_coefficients", path);
  return c;
}

// cam0's T_BS (`T_BS: ... data: [16 numbers]`): the camera's pose in the body frame, which is
// the frame of EuRoC's ground truth. A rotation that is not one is an error: a typo there would
// move every ground-truth pose.
std::optional<Eigen::Isometry3d> ReadBodyToCamera(const fs::path& path) {
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("T_BS:");
  if (at == std::string::npos) return std::nullopt;
  const std::vector<double> m = YamlNumbers(text.substr(at), "data", path);
  if (m.size() != 16) throw std::runtime_error(path.string() + ": T_BS data needs 16 numbers, has " + std::to_string(m.size()));
  const Eigen::Matrix4d t = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(m.data());
  const Eigen::Matrix3d r = t.topLeftCorner<3, 3>();
  if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || r.determinant() < 0 ||
      (t.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw std::runtime_error(path.string() + ": T_BS is not a rigid transform");
  }
  return Eigen::Isometry3d(t);
}

// A camera's data.csv: `timestamp [ns],filename` per line, stamps increasing. With
// `require_images`, every listed image must exist (cam0's); cam1's are checked once paired.
std::vector<SequenceFrame> ReadCameraList(const fs::path& cam, bool require_images) {
  std::ifstream in(cam / "data.csv");
  if (!in) throw std::runtime_error((cam / "data.csv").string() + ": missing frame list");
  std::vector<SequenceFrame> frames;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const size_t comma = line.find(',');
    if (comma == std::string::npos) {
      throw std::runtime_error((cam / "data.csv").string() + ":" + std::to_string(number) +
                               ": expected 'timestamp [ns],filename'");
    }
    SequenceFrame frame;
    frame.stamp = std::stod(line.substr(0, comma)) / 1e9;
    frame.line = number;
    frame.image = (cam / "data" / line.substr(comma + 1)).string();
    if (require_images && !fs::exists(frame.image)) {
      throw std::runtime_error(frame.image + ": missing image (listed in " + (cam / "data.csv").string() + ")");
    }
    if (!frames.empty() && frame.stamp <= frames.back().stamp) {
      throw std::runtime_error((cam / "data.csv").string() + ":" + std::to_string(number) +
                               ": timestamp is not after the previous one");
    }
    frames.push_back(frame);
  }
  if (frames.empty()) throw std::runtime_error((cam / "data.csv").string() + ": lists no frame");
  return frames;
}

// cam1, when it is there, as the right camera of an unrectified rig: every cam0 frame needs its
// pair at the same stamp. Rows of cam1 with no cam0 frame are left out with a warning (EuRoC's
// published clips list a few past cam0's last frame, without images).
void AttachRightCamera(const fs::path& cam1, const std::optional<Eigen::Isometry3d>& body_to_left,
                       Sequence& sequence) {
  const std::vector<SequenceFrame> right = ReadCameraList(cam1, false);
  const std::string list = (cam1 / "data.csv").string();
  size_t r = 0, unpaired = 0;
  for (SequenceFrame& frame : sequence.frames) {
    while (r < right.size() && right[r].stamp < frame.stamp - 1e-4) ++r, ++unpaired;
    if (r == right.size() || std::abs(right[r].stamp - frame.stamp) > 1e-4) {
      throw std::runtime_error(list + ": no row at cam0's stamp " + std::to_string(frame.stamp) +
                               " (cam0/data.csv line " + std::to_string(frame.line) + ")");
    }
    if (!fs::exists(right[r].image)) {
      throw std::runtime_error(right[r].image + ": missing image (listed in " + list + " line " +
                               std::to_string(right[r].line) + ")");
    }
    frame.right = right[r++].image;
  }
  unpaired += right.size() - r;
  if (unpaired > 0) {
    sequence.warnings.push_back(list + ": " + std::to_string(unpaired) +
                                " row(s) at no cam0 stamp left out");
  }
  const std::optional<Eigen::Isometry3d> body_to_right = ReadBodyToCamera(cam1 / "sensor.yaml");
  if (!body_to_left || !body_to_right) {
    throw std::runtime_error((cam1 / "sensor.yaml").string() + ": cam0 and cam1 need T_BS for stereo");
  }
  sequence.rig = StereoRig{sequence.calibration, ReadSensorYaml(cam1 / "sensor.yaml"),
                           body_to_right->inverse() * *body_to_left};
}

}  // namespace

Sequence ReadEurocSequence(const std::string& directory) {
  const fs::path dir = fs::absolute(directory).lexically_normal();
  const fs::path cam0 = dir / "mav0" / "cam0";
  Sequence sequence;
  sequence.root = dir.string();
  sequence.name = dir.filename().string();
  sequence.layout = SequenceLayout::kEuroc;
  sequence.frames = ReadCameraList(cam0, true);
  sequence.frames_listed = sequence.Frames();
  std::vector<std::string> stems;
  for (const auto& frame : sequence.frames) stems.push_back(fs::path(frame.image).stem().string());
  sequence.calibration = ReadSensorYaml(cam0 / "sensor.yaml");
  sequence.calibration_source = (cam0 / "sensor.yaml").string();
  sequence.calibration_keys = {"intrinsics", "resolution", "distortion_coefficients"};
  // Monocular unless rectified (RectifyStereo): the raw pair has no common rows.
  sequence.default_mode = SensorMode::kMono;
  const std::optional<Eigen::Isometry3d> body_to_left = ReadBodyToCamera(cam0 / "sensor.yaml");
  const fs::path gt = dir / "mav0" / "state_groundtruth_estimate0" / "data.csv";
  if (fs::exists(gt)) {
    sequence.groundtruth = gt.string();
    sequence.groundtruth_format = TrajectoryFormat::kEuroc;
    sequence.groundtruth_to_camera = body_to_left;
  }
  if (fs::exists(dir / "mav0" / "cam1" / "data.csv")) AttachRightCamera(dir / "mav0" / "cam1", body_to_left, sequence);
  if (fs::exists(dir / "oracle.txt")) sequence.oracle = (dir / "oracle.txt").string();
  AttachSemanticMasks(sequence, stems);
  return sequence;
}

}  // namespace maskfarm
