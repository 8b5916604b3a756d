// TUM RGB-D folders and the synthetic layout (TUM plus calibration.json, masks/, oracle.txt).
#include "dataset/sequence_reader.h"
#include "evaluation/association.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

struct ListedFile {
  double stamp;
  std::string path;
  int line;
};

// `timestamp filename` lines, as TUM's rgb.txt and depth.txt; comments and header lines skipped.
std::vector<ListedFile> ReadFileList(const fs::path& list) {
  std::ifstream in(list);
  if (!in) throw std::runtime_error(list.string() + ": cannot open file");
  std::vector<ListedFile> files;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream tokens(line);
    std::string stamp_text, path;
    tokens >> stamp_text >> path;
    char* end = nullptr;
    const double stamp = std::strtod(stamp_text.c_str(), &end);
    if (end == stamp_text.c_str() || *end != '\0') {
      if (files.empty() && stamp_text.find_first_of("0123456789") == std::string::npos) continue;
      throw std::runtime_error(list.string() + ":" + std::to_string(number) +
                               ": expected 'timestamp filename'");
    }
    if (path.empty()) {
      throw std::runtime_error(list.string() + ":" + std::to_string(number) + ": no file name");
    }
    if (!files.empty() && stamp <= files.back().stamp) {
      throw std::runtime_error(list.string() + ":" + std::to_string(number) + ": timestamp " +
                               stamp_text + " is not after the previous one");
    }
    files.push_back({stamp, (list.parent_path() / path).lexically_normal().string(), number});
  }
  if (files.empty()) throw std::runtime_error(list.string() + ": lists no frame");
  return files;
}

// The published intrinsics of the TUM RGB-D cameras, for folders without calibration.json.
bool TumIntrinsics(const std::string& name, Calibration& c) {
  c.width = 640;
  c.height = 480;
  c.depth_factor = 5000.0;
  if (name.find("freiburg1") != std::string::npos) {
    c.fx = 517.3, c.fy = 516.5, c.cx = 318.6, c.cy = 255.3;
    c.distortion = {0.2624, -0.9531, -0.0054, 0.0026, 1.1633};
  } else if (name.find("freiburg2") != std::string::npos) {
    c.fx = 520.9, c.fy = 521.0, c.cx = 325.1, c.cy = 249.7;
    c.distortion = {0.2312, -0.7849, -0.0033, -0.0001, 0.9172};
  } else if (name.find("freiburg3") != std::string::npos) {
    c.fx = 535.4, c.fy = 539.2, c.cx = 320.1, c.cy = 247.6;
  } else {
    return false;
  }
  return true;
}

// The keys calibration.json may hold (docs/dataset.md, "Bring your own data").
const std::vector<std::string> kCalibrationKeys = {"fx", "fy", "cx", "cy", "width", "height",
                                                   "depth_factor", "baseline", "distortion", "mode",
                                                   "fps"};  // fps: informative, read by nothing

// Edit distance, for naming the known key a misspelt one was meant to be.
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The known key closest to `key`: by shared words first ("depth_scale" is "depth_factor"), then
// by spelling.
std::string NearestKey(const std::string& key, const std::vector<std::string>& known) {
  const std::string stem = key.substr(0, key.find('_'));
  std::string best = known.front();
  size_t best_distance = std::string::npos;
  for (const std::string& k : known) {
    const size_t distance = k.rfind(stem + "_", 0) == 0 ? 0 : EditDistance(key, k);
    if (distance < best_distance) best = k, best_distance = distance;
  }
  return best;
}

// Every key of calibration.json is known: an unknown one is a misspelling (or a unit another
// tool calls differently), and ignoring it would read the data wrongly without a word.
Calibration ReadCalibrationJson(const fs::path& path, std::string& mode, std::vector<std::string>& keys) {
  std::ifstream in(path);
  nlohmann::json j;
  try {
    in >> j;
    if (!j.is_object()) throw std::runtime_error("expected a JSON object");
    for (const auto& item : j.items()) {
      if (std::find(kCalibrationKeys.begin(), kCalibrationKeys.end(), item.key()) == kCalibrationKeys.end()) {
        throw std::runtime_error("unknown key \"" + item.key() + "\" (did you mean \"" +
                                 NearestKey(item.key(), kCalibrationKeys) + "\"?)");
      }
      keys.push_back(item.key());
    }
    Calibration c;
    c.fx = j.at("fx").get<double>();
    c.fy = j.at("fy").get<double>();
    c.cx = j.at("cx").get<double>();
    c.cy = j.at("cy").get<double>();
    c.width = j.at("width").get<int>();
    c.height = j.at("height").get<int>();
    c.depth_factor = j.value("depth_factor", 5000.0);
    c.baseline = j.value("baseline", 0.0);
    c.distortion = j.value("distortion", std::vector<double>{});
    mode = j.value("mode", std::string());
    if (!(c.fx > 0 && c.fy > 0 && c.width > 0 && c.height > 0 && c.depth_factor > 0)) {
      throw std::runtime_error("fx, fy, width, height and depth_factor must be positive");
    }
    if (!c.distortion.empty() && c.distortion.size() != 4 && c.distortion.size() != 5) {
      throw std::runtime_error("distortion needs 4 or 5 numbers (k1 k2 p1 p2 [k3])");
    }
    return c;
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": bad calibration: " + e.what());
  }
}

void RequireFile(const std::string& path, const char* what) {
  if (!fs::exists(path)) throw std::runtime_error(path + ": missing " + std::string(what));
}

// For each entry of `reference`, the index of its partner in `other` (-1: none), paired as
// TUM's associate.py does (one to one, closest first, within max_dt).
std::vector<long> Partners(const std::vector<ListedFile>& reference, const std::vector<ListedFile>& other, double max_dt) {
  std::vector<double> a, b;
  for (const auto& f : reference) a.push_back(f.stamp);
  for (const auto& f : other) b.push_back(f.stamp);
  std::vector<long> partner(reference.size(), -1);
  for (auto [r, o] : AssociateTum(a, b, max_dt)) partner[r] = static_cast<long>(o);
  return partner;
}

// The frames: rgb with its depth (paired as TUM's associate.py does; only paired frames are kept,
// as in every TUM RGB-D evaluation, and the others are listed as dropped) and its right image.
// Returns the kept frames' stems.
std::vector<std::string> PairFrames(const fs::path& dir, Sequence& sequence, bool& has_depth, bool& has_right) {
  const std::vector<ListedFile> rgb = ReadFileList(dir / "rgb.txt");
  std::vector<ListedFile> depth, right;
  if (fs::exists(dir / "depth.txt")) depth = ReadFileList(dir / "depth.txt");
  if (fs::exists(dir / "right.txt")) right = ReadFileList(dir / "right.txt");
  has_depth = !depth.empty();
  has_right = !right.empty();
  if (!right.empty() && right.size() != rgb.size()) {
    throw std::runtime_error((dir / "right.txt").string() + ": " + std::to_string(right.size()) +
                             " frames, rgb.txt has " + std::to_string(rgb.size()));
  }
  const std::vector<long> depth_of = Partners(rgb, depth, kTumMaxDt), right_of = Partners(rgb, right, 0.005);
  std::vector<std::string> stems;
  sequence.frames_listed = static_cast<int>(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i) {
    if (!depth.empty() && depth_of[i] < 0) {
      sequence.dropped.push_back({rgb[i].line, rgb[i].path, "no depth image within 0.02 s in depth.txt"});
      continue;
    }
    SequenceFrame frame;
    frame.stamp = rgb[i].stamp;
    frame.line = rgb[i].line;
    frame.image = rgb[i].path;
    RequireFile(frame.image, "image");
    if (depth_of[i] >= 0) {
      frame.depth = depth[static_cast<size_t>(depth_of[i])].path;
      RequireFile(frame.depth, "depth image");
    }
    if (!right.empty()) {
      if (right_of[i] < 0) {
        throw std::runtime_error((dir / "right.txt").string() + ": no right image for " + rgb[i].path);
      }
      frame.right = right[static_cast<size_t>(right_of[i])].path;
      RequireFile(frame.right, "right image");
    }
    sequence.frames.push_back(frame);
    stems.push_back(fs::path(rgb[i].path).stem().string());
  }
  if (sequence.frames.empty()) {
    throw std::runtime_error((dir / "depth.txt").string() + ": no depth image within 0.02 s of any rgb frame");
  }
  return stems;
}

}  // namespace

Sequence ReadTumSequence(const std::string& directory, SequenceLayout layout) {
  const fs::path dir = fs::absolute(directory).lexically_normal();
  Sequence sequence;
  sequence.root = dir.string();
  sequence.name = dir.filename().string();
  sequence.layout = layout;
  bool has_depth = false, has_right = false;
  const std::vector<std::string> stems = PairFrames(dir, sequence, has_depth, has_right);

  std::string mode;
  if (fs::exists(dir / "calibration.json")) {
    sequence.calibration = ReadCalibrationJson(dir / "calibration.json", mode, sequence.calibration_keys);
    sequence.calibration_source = (dir / "calibration.json").string();
  } else if (TumIntrinsics(sequence.name, sequence.calibration)) {
    sequence.calibration_source = "TUM's published intrinsics for " + sequence.name;
  } else {
    throw std::runtime_error((dir / "calibration.json").string() +
                             ": calibration missing (and the folder name names no TUM camera "
                             "freiburg1/2/3)");
  }
  sequence.default_mode = !mode.empty() ? ParseSensorMode(mode)
                          : has_depth   ? SensorMode::kRgbd
                          : has_right   ? SensorMode::kStereo
                                        : SensorMode::kMono;
  if (fs::exists(dir / "groundtruth.txt")) sequence.groundtruth = (dir / "groundtruth.txt").string();
  if (fs::exists(dir / "oracle.txt")) sequence.oracle = (dir / "oracle.txt").string();
  AttachSemanticMasks(sequence, stems);
  return sequence;
}

}  // namespace maskfarm
