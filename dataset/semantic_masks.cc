#include "dataset/semantic_masks.h"

#include "dataset/frame_image.h"
#include "dataset/sequence_reader.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

void AttachSemanticMasks(Sequence& sequence, const std::vector<std::string>& stems) {
  const fs::path root(sequence.root);
  const size_t frames = sequence.frames.size();
  if (fs::is_directory(root / "masks")) {
    sequence.mask_source = MaskSource::kClassFiles;
    for (const auto& entry : fs::directory_iterator(root / "masks")) {
      if (entry.is_directory()) sequence.classes.push_back(entry.path().filename().string());
    }
    std::sort(sequence.classes.begin(), sequence.classes.end());
    std::vector<bool> incomplete(frames, false);
    for (const std::string& cls : sequence.classes) {
      std::vector<std::string> files(frames);
      for (size_t f = 0; f < frames; ++f) {
        const fs::path file = root / "masks" / cls / (stems[f] + ".png");
        if (fs::exists(file)) files[f] = file.string();
        else incomplete[f] = true;
      }
      sequence.mask_files.push_back(std::move(files));
    }
    sequence.frames_without_masks =
        static_cast<size_t>(std::count(incomplete.begin(), incomplete.end(), true));
    return;
  }
  if (!fs::is_directory(root / "labels")) return;
  const fs::path classes_json = root / "classes.json";
  std::ifstream in(classes_json);
  if (!in) throw std::runtime_error(classes_json.string() + ": missing (labels/ needs it)");
  nlohmann::json j;
  std::map<std::string, std::vector<int>> by_class;
  try {
    in >> j;
    for (const auto& [id, name] : j.items()) by_class[name.get<std::string>()].push_back(std::stoi(id));
  } catch (const std::exception& e) {
    throw std::runtime_error(classes_json.string() + ": expected {\"label id\": \"class\"}: " +
                             e.what());
  }
  sequence.mask_source = MaskSource::kLabelImage;
  for (const auto& [name, ids] : by_class) {
    sequence.classes.push_back(name);
    sequence.class_labels.push_back(ids);
  }
  for (size_t f = 0; f < frames; ++f) {
    const fs::path file = root / "labels" / (stems[f] + ".png");
    if (fs::exists(file)) {
      sequence.label_files.push_back(file.string());
    } else {
      sequence.label_files.emplace_back();
      ++sequence.frames_without_masks;
    }
  }
}

namespace {

cv::Mat ReadMaskImage(const std::string& path, const Calibration& calibration) {
  const cv::Mat image = ReadFrameImage(path, cv::IMREAD_UNCHANGED, calibration, "mask");
  if (image.channels() != 1) throw std::runtime_error(path + ": mask must have one channel");
  return image;
}

}  // namespace

cv::Mat LoadClassMask(const Sequence& sequence, int frame, int cls) {
  const auto f = static_cast<size_t>(frame);
  const auto c = static_cast<size_t>(cls);
  if (sequence.mask_source == MaskSource::kClassFiles) {
    const std::string& path = sequence.mask_files[c][f];
    if (path.empty()) return {};
    cv::Mat mask = ReadMaskImage(path, sequence.calibration);
    if (mask.depth() != CV_8U) mask = mask != 0;
    return mask;
  }
  if (sequence.mask_source == MaskSource::kLabelImage) {
    const std::string& path = sequence.label_files[f];
    if (path.empty()) return {};
    const cv::Mat labels = ReadMaskImage(path, sequence.calibration);
    cv::Mat mask = cv::Mat::zeros(labels.size(), CV_8U);
    cv::Mat labels32;
    labels.convertTo(labels32, CV_32S);
    for (int id : sequence.class_labels[c]) mask.setTo(255, labels32 == id);
    return mask;
  }
  return {};
}

}  // namespace maskfarm
