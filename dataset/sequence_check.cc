#include "dataset/sequence_check.h"

#include "core/usage_error.h"
#include "dataset/frame_image.h"
#include "dataset/semantic_masks.h"
#include "evaluation/association.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

void CheckOptions::Check() const {
  if (!(min_groundtruth_coverage >= 0 && min_groundtruth_coverage <= 1)) {
    throw std::invalid_argument("the minimum ground-truth coverage must be in [0, 1]");
  }
}

namespace {

std::string Percent(double share) {
  std::ostringstream out;
  out.precision(share < 0.1 ? 2 : 3);
  out << 100 * share << " %";
  return out.str();
}

std::string FrameList(const Sequence& s) {
  const fs::path root(s.root);
  switch (s.layout) {
    case SequenceLayout::kKitti: return (root / "times.txt").string();
    case SequenceLayout::kEuroc: return (root / "mav0" / "cam0" / "data.csv").string();
    default: return (root / "rgb.txt").string();
  }
}

// Per class: frames with a file, frames where it has a pixel, its mean area there. The first
// mask that cannot be read is a problem.
void CheckMasks(const Sequence& s, SequenceCheck& check) {
  const int frames = s.Frames(), classes = s.Classes();
  std::vector<double> area(static_cast<size_t>(frames * classes), 0.0);  // 0: absent
  std::mutex mutex;
  std::string error;
  tbb::parallel_for(0, frames, [&](int f) {
    for (int c = 0; c < classes; ++c) {
      try {
        const cv::Mat mask = LoadClassMask(s, f, c);
        if (mask.empty()) continue;
        const size_t i = static_cast<size_t>(f * classes + c);
        area[i] = static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (error.empty()) error = e.what();
      }
    }
  });
  if (!error.empty()) check.problems.push_back(error);
  for (int c = 0; c < classes; ++c) {
    ClassCheck cls;
    cls.name = s.classes[static_cast<size_t>(c)];
    double total = 0;
    for (int f = 0; f < frames; ++f) {
      const size_t i = static_cast<size_t>(f * classes + c);
      const auto file = static_cast<size_t>(f);
      cls.frames_with_file += s.mask_source == MaskSource::kClassFiles
                                  ? !s.mask_files[static_cast<size_t>(c)][file].empty()
                                  : !s.label_files[file].empty();
      cls.frames_present += area[i] > 0;
      total += area[i];
    }
    if (cls.frames_present > 0) cls.mean_area = total / cls.frames_present;
    if (cls.frames_present == 0 && error.empty()) {
      check.warnings.push_back("class " + cls.name + " is never present (no pixel in any frame)");
    } else if (cls.mean_area > 0.8) {
      check.warnings.push_back("class " + cls.name + " covers " + Percent(cls.mean_area) +
                               " of the image where present: inverted masks (nonzero must be the class)?");
    }
    check.classes.push_back(cls);
  }
}

void CheckMaskFolders(const Sequence& s, SequenceCheck& check) {
  if (s.mask_source == MaskSource::kNone) {
    check.problems.push_back(s.root + ": no masks/ or labels/ folder: no class to label");
    return;
  }
  if (s.classes.empty()) check.problems.push_back(s.root + "/masks: no class folder in it");
  for (const MaskFolder& folder : s.mask_folders) {
    if (folder.matched > 0) continue;
    std::string found;
    for (const std::string& name : folder.unmatched) found += (found.empty() ? "" : ", ") + name;
    if (folder.files > static_cast<int>(folder.unmatched.size())) found += ", ...";
    const std::string expected = fs::path(s.frames.front().image).stem().string() + ".png";
    check.problems.push_back(folder.path + ": no file is a frame's mask (names must be the frames' image names, e.g. " +
                             expected + "; " + (folder.files ? "found " + found : std::string("the folder is empty")) + ")");
  }
  if (s.frames_without_masks > 0) {
    check.warnings.push_back(std::to_string(s.frames_without_masks) + " of " + std::to_string(s.Frames()) +
                             " frames lack a mask file for some class (read as: the class is absent there)");
  }
}

// The first frame's files against the calibration (size) and the depth's unit: a mismatch there
// would otherwise stop the whole job in the feature cache, or scale every depth wrongly. The
// depth's median in metres must be one a camera sees (0.1-30 m); else depth_factor is likely
// another unit's (a RealSense's millimetres are depth_factor 1000, TUM's 5000).
void CheckFirstFrame(const Sequence& s, SequenceCheck& check) {
  const SequenceFrame& first = s.frames.front();
  try {
    ReadFrameImage(first.image, cv::IMREAD_UNCHANGED, s.calibration);
    if (!first.right.empty()) ReadFrameImage(first.right, cv::IMREAD_UNCHANGED, s.calibration, "right image");
    if (first.depth.empty()) return;
    const cv::Mat depth = ReadFrameImage(first.depth, cv::IMREAD_UNCHANGED, s.calibration, "depth image");
    if (depth.type() != CV_16UC1) {
      check.problems.push_back(first.depth + ": depth must be a 16-bit one-channel PNG");
      return;
    }
    std::vector<uint16_t> values;
    for (auto it = depth.begin<uint16_t>(); it != depth.end<uint16_t>(); ++it) {
      if (*it > 0) values.push_back(*it);
    }
    if (values.empty()) {
      check.warnings.push_back(first.depth + ": the first depth image has no valid pixel");
      return;
    }
    std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
    const double metres = values[values.size() / 2] / s.calibration.depth_factor;
    if (metres < 0.1 || metres > 30) {
      std::ostringstream problem;
      problem << first.depth << ": median depth " << metres << " m with depth_factor " << s.calibration.depth_factor
              << ": another unit? (" << s.calibration_source << ")";
      check.problems.push_back(problem.str());
    }
  } catch (const std::exception& e) {
    check.problems.push_back(e.what());
  }
}

void CheckGroundTruth(const Sequence& s, const CheckOptions& options, SequenceCheck& check) {
  check.groundtruth = s.groundtruth;
  if (s.groundtruth.empty()) {
    check.problems.push_back(s.root + ": no ground truth (groundtruth.txt): every run is scored against it");
    return;
  }
  Trajectory truth;
  try {
    truth = ReadGroundTruth(s);
  } catch (const std::exception& e) {
    check.problems.push_back(e.what());
    return;
  }
  const std::vector<double> stamps = s.Stamps();
  const size_t matched = AssociateTum(truth.stamps, stamps, kTumMaxDt).size();
  check.groundtruth_coverage = static_cast<double>(matched) / static_cast<double>(stamps.size());
  if (matched == 0) check.clock_offset = truth.stamps.front() - stamps.front();
  if (check.groundtruth_coverage >= options.min_groundtruth_coverage) return;
  std::ostringstream problem;
  problem << s.groundtruth << ": ground truth is within 0.02 s of " << matched << " of " << stamps.size()
          << " frames (" << Percent(check.groundtruth_coverage) << "), at least "
          << Percent(options.min_groundtruth_coverage) << " needed";
  if (check.clock_offset) {
    problem.precision(12);
    problem << "; its first stamp is " << *check.clock_offset
            << " s after the first frame's: are they on one clock?";
  }
  check.problems.push_back(problem.str());
}

void CheckDropped(const Sequence& s, const CheckOptions& options, SequenceCheck& check) {
  if (s.dropped.empty()) return;
  const DroppedFrame& first = s.dropped.front();
  const std::string what = FrameList(s) + ": " + std::to_string(s.dropped.size()) + " listed frame(s) left out, first line " +
                           std::to_string(first.line) + " (" + fs::path(first.file).filename().string() + "): " + first.reason;
  if (options.allow_dropped_frames) {
    check.warnings.push_back(what + " (allowed; the export maps rows to list lines)");
  } else {
    check.problems.push_back(what + " (give --allow-dropped-frames to annotate the frames kept)");
  }
}

}  // namespace

SequenceCheck CheckSequence(const Sequence& s, const CheckOptions& options) {
  SequenceCheck check;
  check.name = s.name;
  check.root = s.root;
  check.layout = LayoutName(s.layout);
  check.frames_listed = s.frames_listed;
  check.frames = s.Frames();
  check.depth_paired = static_cast<int>(std::count_if(s.frames.begin(), s.frames.end(),
                                                      [](const SequenceFrame& f) { return !f.depth.empty(); }));
  check.dropped = s.dropped;
  check.calibration_source = s.calibration_source;
  check.calibration_keys = s.calibration_keys;
  check.warnings = s.warnings;
  CheckDropped(s, options, check);
  CheckFirstFrame(s, check);
  CheckMaskFolders(s, check);
  if (s.mask_source != MaskSource::kNone) CheckMasks(s, check);
  CheckGroundTruth(s, options, check);
  return check;
}

SequenceCheck CheckUnreadable(const UnreadableSequence& unreadable) {
  SequenceCheck check;
  check.name = unreadable.name;
  check.root = unreadable.root;
  check.problems.push_back(unreadable.error);
  return check;
}

std::vector<SequenceCheck> CheckDataset(const DatasetScan& scan, const std::vector<std::string>& names,
                                        const CheckOptions& options) {
  std::vector<SequenceCheck> checks;
  const auto chosen = [&](const std::string& name) {
    return names.empty() || std::find(names.begin(), names.end(), name) != names.end();
  };
  for (const std::string& name : names) {
    const bool known = std::any_of(scan.sequences.begin(), scan.sequences.end(), [&](const Sequence& s) { return s.name == name; }) ||
                       std::any_of(scan.unreadable.begin(), scan.unreadable.end(), [&](const UnreadableSequence& u) { return u.name == name; });
    if (!known) throw UsageError("no sequence named '" + name + "' in the dataset");
  }
  for (const Sequence& s : scan.sequences) {
    if (chosen(s.name)) checks.push_back(CheckSequence(s, options));
  }
  for (const UnreadableSequence& u : scan.unreadable) {
    if (chosen(u.name)) checks.push_back(CheckUnreadable(u));
  }
  std::sort(checks.begin(), checks.end(), [](const SequenceCheck& a, const SequenceCheck& b) { return a.name < b.name; });
  return checks;
}

std::string Verdict(const SequenceCheck& check) {
  if (check.Usable()) return check.name + ": usable";
  std::string verdict = check.name + ": unusable: " + check.problems.front();
  if (check.problems.size() > 1) verdict += " (and " + std::to_string(check.problems.size() - 1) + " more problem(s): maskfarm check)";
  return verdict;
}

std::string FormatCheck(const SequenceCheck& c) {
  std::ostringstream out;
  out << c.name << ": " << (c.Usable() ? "usable" : "UNUSABLE") << "\n";
  if (!c.layout.empty()) {
    out << "  layout " << c.layout << ", " << c.frames_listed << " frames listed, " << c.frames << " kept";
    if (c.depth_paired > 0) out << " (" << c.depth_paired << " with depth)";
    out << "\n  calibration: " << (c.calibration_source.empty() ? "(none)" : c.calibration_source);
    if (!c.calibration_keys.empty()) {
      out << " [";
      for (size_t i = 0; i < c.calibration_keys.size(); ++i) out << (i ? " " : "") << c.calibration_keys[i];
      out << "]";
    }
    out << "\n  ground truth: " << (c.groundtruth.empty() ? "(none)" : c.groundtruth) << ", covers "
        << Percent(c.groundtruth_coverage) << " of the frames\n";
    for (const ClassCheck& cls : c.classes) {
      out << "  class " << cls.name << ": mask files for " << cls.frames_with_file << " frames, present in "
          << cls.frames_present << ", mean area " << Percent(cls.mean_area) << "\n";
    }
  }
  for (const std::string& p : c.problems) out << "  problem: " << p << "\n";
  for (const std::string& w : c.warnings) out << "  warning: " << w << "\n";
  return out.str();
}

std::string CheckJson(const std::vector<SequenceCheck>& checks, const std::vector<std::string>& warnings) {
  nlohmann::json sequences = nlohmann::json::array();
  for (const SequenceCheck& c : checks) {
    nlohmann::json classes = nlohmann::json::array();
    for (const ClassCheck& cls : c.classes) {
      classes.push_back({{"name", cls.name}, {"frames_with_file", cls.frames_with_file},
                         {"frames_present", cls.frames_present}, {"mean_area", cls.mean_area}});
    }
    nlohmann::json dropped = nlohmann::json::array();
    for (const DroppedFrame& d : c.dropped) dropped.push_back({{"line", d.line}, {"file", d.file}, {"reason", d.reason}});
    nlohmann::json j = {{"name", c.name}, {"root", c.root}, {"usable", c.Usable()}, {"layout", c.layout},
                        {"frames_listed", c.frames_listed}, {"frames", c.frames}, {"depth_paired", c.depth_paired},
                        {"dropped", dropped}, {"classes", classes},
                        {"calibration", {{"source", c.calibration_source}, {"keys", c.calibration_keys}}},
                        {"groundtruth", {{"file", c.groundtruth}, {"coverage", c.groundtruth_coverage}}},
                        {"problems", c.problems}, {"warnings", c.warnings}};
    if (c.clock_offset) j["groundtruth"]["clock_offset"] = *c.clock_offset;
    sequences.push_back(j);
  }
  return nlohmann::json{{"sequences", sequences}, {"warnings", warnings}}.dump(2);
}

}  // namespace maskfarm
