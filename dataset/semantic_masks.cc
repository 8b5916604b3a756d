#include "dataset/semantic_masks.h"

#include "dataset/frame_image.h"
#include "dataset/palette_png.h"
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

namespace {

// The files of a mask folder against the frames' stems: which frame each names (by stem.png).
MaskFolder ScanMaskFolder(const fs::path& folder, const std::vector<std::string>& stems,
                          std::vector<std::string>& files) {
  std::map<std::string, size_t> frame_of;
  for (size_t f = 0; f < stems.size(); ++f) frame_of.emplace(stems[f] + ".png", f);
  MaskFolder scan;
  scan.path = folder.string();
  files.assign(stems.size(), std::string());
  std::vector<std::string> unmatched;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    if (!entry.is_regular_file(error) || IsHidden(entry.path())) continue;
    ++scan.files;
    const std::string name = entry.path().filename().string();
    const auto it = frame_of.find(name);
    if (it == frame_of.end()) {
      unmatched.push_back(name);
    } else {
      files[it->second] = entry.path().string();
      ++scan.matched;
    }
  }
  std::sort(unmatched.begin(), unmatched.end());
  if (unmatched.size() > MaskFolder::kUnmatchedShown) unmatched.resize(MaskFolder::kUnmatchedShown);
  scan.unmatched = unmatched;
  return scan;
}

// classes.json: an object {"label id": "class name"}; ids are integers, several may name one class.
std::map<std::string, std::vector<int>> ReadClassesJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": missing (labels/ needs it)");
  nlohmann::json j;
  std::map<std::string, std::vector<int>> by_class;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": not JSON: " + e.what());
  }
  if (!j.is_object()) {
    throw std::runtime_error(path.string() + ": expected an object {\"label id\": \"class name\"} (e.g. "
                             "{\"1\": \"person\"}), found a " + std::string(j.type_name()));
  }
  for (const auto& [id, name] : j.items()) {
    size_t end = 0;
    int value = -1;
    try {
      value = std::stoi(id, &end);
    } catch (const std::exception&) {
      end = 0;
    }
    if (end != id.size() || value < 0 || value > 65535 || !name.is_string()) {
      throw std::runtime_error(path.string() + ": \"" + id + "\": expected a label id 0..65535 naming a class (a string)");
    }
    by_class[name.get<std::string>()].push_back(value);
  }
  if (by_class.empty()) throw std::runtime_error(path.string() + ": names no class");
  return by_class;
}

void AttachClassFiles(Sequence& sequence, const std::vector<std::string>& stems) {
  const fs::path masks = fs::path(sequence.root) / "masks";
  sequence.mask_source = MaskSource::kClassFiles;
  std::vector<fs::path> folders;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(masks, error)) {
    if (!entry.is_directory(error)) continue;
    if (IsHidden(entry.path())) {
      sequence.warnings.push_back(entry.path().string() + ": hidden folder skipped (not a class)");
    } else {
      folders.push_back(entry.path());
    }
  }
  std::sort(folders.begin(), folders.end());
  std::vector<bool> incomplete(stems.size(), false);
  for (const fs::path& folder : folders) {
    std::vector<std::string> files;
    sequence.mask_folders.push_back(ScanMaskFolder(folder, stems, files));
    for (size_t f = 0; f < files.size(); ++f) incomplete[f] = incomplete[f] || files[f].empty();
    sequence.classes.push_back(folder.filename().string());
    sequence.mask_files.push_back(std::move(files));
  }
  sequence.frames_without_masks =
      static_cast<size_t>(std::count(incomplete.begin(), incomplete.end(), true));
}

void AttachLabelImages(Sequence& sequence, const std::vector<std::string>& stems) {
  const fs::path root(sequence.root);
  sequence.mask_source = MaskSource::kLabelImage;
  for (const auto& [name, ids] : ReadClassesJson(root / "classes.json")) {
    sequence.classes.push_back(name);
    sequence.class_labels.push_back(ids);
  }
  sequence.mask_folders.push_back(ScanMaskFolder(root / "labels", stems, sequence.label_files));
  sequence.frames_without_masks = static_cast<size_t>(
      std::count(sequence.label_files.begin(), sequence.label_files.end(), std::string()));
}

}  // namespace

void AttachSemanticMasks(Sequence& sequence, const std::vector<std::string>& stems) {
  const fs::path root(sequence.root);
  if (fs::is_directory(root / "masks")) {
    AttachClassFiles(sequence, stems);
  } else if (fs::is_directory(root / "labels")) {
    AttachLabelImages(sequence, stems);
  }
}

namespace {

// A mask or label image: grey (8 or 16 bits), or indexed colour read as its indices.
cv::Mat ReadMaskImage(const std::string& path, const Calibration& calibration) {
  if (const auto palette = ReadPngPalette(path)) {
    return PaletteIndices(ReadFrameImage(path, cv::IMREAD_COLOR, calibration, "mask"), *palette, path);
  }
  const cv::Mat image = ReadFrameImage(path, cv::IMREAD_UNCHANGED, calibration, "mask");
  if (image.channels() != 1) {
    throw std::runtime_error(path + ": mask has " + std::to_string(image.channels()) +
                             " channels; it must be grey (8 or 16 bits) or an indexed-colour PNG");
  }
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
