#include "results/training_frames.h"

#include "aggregator/aggregation_options.h"
#include "dataset/semantic_masks.h"
#include "dataset/sequence_reader.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

bool SamePath(const std::string& a, const std::string& b) {
  return fs::path(a).lexically_normal() == fs::path(b).lexically_normal();
}

// The folder must still hold the frames that were annotated, in the same order: the label's rows
// are those frames, and a row paired with another image would teach the wrong thing.
void CheckSameFrames(const SequenceResults& results, const Sequence& sequence) {
  const SequenceRecord& record = results.sequence;
  const std::string where = results.root + ": ";
  if (sequence.Frames() != record.frames) {
    throw std::runtime_error(where + "holds " + std::to_string(sequence.Frames()) + " frames, " +
                             std::to_string(record.frames) + " were annotated (the data changed since)");
  }
  for (int f = 0; f < record.frames; ++f) {
    const SequenceFrame& frame = sequence.frames[static_cast<size_t>(f)];
    if (!SamePath(frame.image, results.images[static_cast<size_t>(f)])) {
      throw std::runtime_error(where + "frame " + std::to_string(f) + " is " + frame.image + ", " +
                               results.images[static_cast<size_t>(f)] +
                               " was annotated (the data changed since)");
    }
  }
}

std::string MaskFile(const Sequence& sequence, int cls, int frame) {
  if (cls < 0) return "";
  if (sequence.mask_source == MaskSource::kClassFiles) {
    return sequence.mask_files[static_cast<size_t>(cls)][static_cast<size_t>(frame)];
  }
  if (sequence.mask_source == MaskSource::kLabelImage) return sequence.label_files[static_cast<size_t>(frame)];
  return "";
}

ExportedClass ClassOf(const Sequence& sequence, const std::string& name) {
  ExportedClass c;
  c.name = name;
  const auto it = std::find(sequence.classes.begin(), sequence.classes.end(), name);
  if (it == sequence.classes.end()) {
    c.why_not = "absent";
    return c;
  }
  c.column = static_cast<int>(it - sequence.classes.begin());
  c.informative = true;
  if (sequence.mask_source == MaskSource::kLabelImage) c.label_ids = sequence.class_labels[static_cast<size_t>(c.column)];
  return c;
}

}  // namespace

TrainingFrames ReadTrainingFrames(const Sequence& sequence, const std::vector<std::string>& classes) {
  TrainingFrames out;
  out.camera = sequence.calibration;
  for (const std::string& name : classes) out.classes.push_back(ClassOf(sequence, name));
  for (int f = 0; f < sequence.Frames(); ++f) {
    const SequenceFrame& frame = sequence.frames[static_cast<size_t>(f)];
    ExportedFrame row;
    row.list_line = frame.line;
    row.stamp = frame.stamp;
    row.rgb = frame.image;
    row.depth = frame.depth;
    row.right = frame.right;
    for (ExportedClass& c : out.classes) {
      row.masks.push_back(MaskFile(sequence, c.column, f));
      const cv::Mat mask = c.column < 0 ? cv::Mat() : LoadClassMask(sequence, f, c.column);
      const bool present = !mask.empty() && cv::countNonZero(mask) > 0;
      row.present.push_back(present);
      c.present_frames += present;
    }
    out.frames.push_back(std::move(row));
  }
  for (ExportedClass& c : out.classes) {
    if (c.column >= 0 && c.present_frames == 0) {
      c.informative = false;
      c.why_not = "never present";
    }
  }
  return out;
}

TrainingFrames LoadTrainingFrames(const SequenceResults& results, const std::vector<std::string>& classes) {
  const Sequence sequence = ReadSequence(results.root);
  CheckSameFrames(results, sequence);
  TrainingFrames out = ReadTrainingFrames(sequence, classes);
  // A constant column of R: masking the class on some frames and not others never changed a
  // sampled score. With one class the label still rests on evidence when never and always
  // masking differ (the fallback between them was chosen on their runs); with several, always
  // masking masks the others too and says nothing of this one.
  const auto& never = results.no_mask.in_sample.usm;
  const auto& always = results.full_mask.in_sample.usm;
  const bool baselines_differ = results.sequence.classes.size() == 1 && never && always &&
                                NoiseModel{results.sigma_a, results.sigma_r}.Significant(*never, *always);
  for (ExportedClass& c : out.classes) {
    if (!c.informative || baselines_differ) continue;
    for (const RColumnRecord& r : results.r) {
      if (r.class_index == c.column && !r.informative) {
        c.informative = false;
        c.why_not = "no evidence";
      }
    }
  }
  return out;
}

nlohmann::json ClassInfoJson(const TrainingFrames& t) {
  nlohmann::json classes = nlohmann::json::array();
  for (const ExportedClass& c : t.classes) {
    nlohmann::json j = {{"name", c.name},
                        {"in_sequence", c.column >= 0},
                        {"present_frames", c.present_frames},
                        {"informative", c.informative},
                        {"why_not", c.why_not}};
    if (!c.label_ids.empty()) j["label_ids"] = c.label_ids;
    classes.push_back(j);
  }
  return classes;
}

nlohmann::json FrameRowsJson(const TrainingFrames& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (size_t f = 0; f < t.frames.size(); ++f) {
    const ExportedFrame& frame = t.frames[f];
    nlohmann::json masks = nlohmann::json::array(), present = nlohmann::json::array();
    for (size_t c = 0; c < t.classes.size(); ++c) {
      masks.push_back(frame.masks[c].empty() ? nlohmann::json(nullptr) : nlohmann::json(frame.masks[c]));
      present.push_back(static_cast<int>(frame.present[c]));
    }
    nlohmann::json row = {{"row", f},         {"list_line", frame.list_line}, {"stamp", frame.stamp},
                          {"rgb", frame.rgb}, {"masks", masks},               {"present", present}};
    if (!frame.depth.empty()) row["depth"] = frame.depth;
    if (!frame.right.empty()) row["right"] = frame.right;
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json CameraJson(const TrainingFrames& t) {
  const Calibration& c = t.camera;
  nlohmann::json camera = {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx},
                           {"cy", c.cy}, {"distortion", c.distortion}, {"depth_factor", c.depth_factor}};
  if (c.baseline > 0) camera["baseline"] = c.baseline;
  return camera;
}

}  // namespace maskfarm
