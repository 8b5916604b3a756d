#include "annotator/prepared_sequence.h"

#include "annotator/progress.h"
#include "annotator/run_scoring.h"
#include "dataset/frame_image.h"
#include "dataset/semantic_masks.h"
#include "sampler/random.h"
#include "slam_runner/feature_cache.h"

#include <opencv2/imgcodecs.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

void CheckSequence(const Sequence& s, const FarmConfig& config, SensorMode mode) {
  if (s.Classes() == 0) {
    throw std::runtime_error(s.root +
                             ": no semantic masks (masks/<class>/ or labels/ with classes.json)");
  }
  if (s.Classes() > 32) throw std::runtime_error(s.root + ": more than 32 classes");
  if (s.groundtruth.empty())
    throw std::runtime_error(s.root + ": no ground truth to score runs against");
  if (!s.Supports(mode)) {
    throw std::runtime_error(s.root + ": the sequence has no " + SensorModeName(mode) + " data");
  }
  if (s.Frames() < std::min(config.k0, config.k1)) {
    throw std::runtime_error(
        s.root + ": " + std::to_string(s.Frames()) + " frames, fewer than min(k0, k1) = " +
        std::to_string(std::min(config.k0, config.k1)) + ": no temporal mask satisfies k0/k1");
  }
}

// Decodes every image and mask once (in parallel): a corrupt file stops the job before it starts.
void CheckImages(const Sequence& s) {
  tbb::parallel_for(0, s.Frames(), [&](int f) {
    const auto& frame = s.frames[static_cast<size_t>(f)];
    for (const std::string* path : {&frame.image, &frame.depth, &frame.right}) {
      if (!path->empty()) ReadFrameImage(*path, cv::IMREAD_UNCHANGED, s.calibration);
    }
    for (int c = 0; c < s.Classes(); ++c) LoadClassMask(s, f, c);
  });
}

// The feature cache is derived data, keyed by the content it was built from.
std::string BuildFeatureCache(const Sequence& sequence, SensorMode mode, const std::string& hash,
                              const std::string& database, bool show_progress) {
  const fs::path dir = fs::path(WorkDir(database)) / "cache";
  fs::create_directories(dir);
  const std::string path =
      (dir / (sequence.name + "-" + SensorModeName(mode) + "-" + hash + ".features")).string();
  if (fs::exists(path)) return path;
  FeatureCacheOptions options;
  options.mode = mode;
  Progress progress("features " + sequence.name, sequence.Frames(), show_progress);
  FeatureCache::Build(sequence, options, [&](int done, int) { progress.Update(done); }).Save(path);
  progress.Finish();
  return path;
}

}  // namespace

std::string WorkDir(const std::string& database) {
  // Absolute: workers and external SLAMs run in other working directories.
  return fs::absolute(database).lexically_normal().string() + ".work";
}

std::string DataHash(const Sequence& s) {
  std::string identity = s.name + "|" + LayoutName(s.layout) + "|";
  auto add_file = [&](const std::string& path) {
    std::error_code error;
    const auto size = fs::file_size(path, error);
    identity += fs::path(path).filename().string() + ":" + std::to_string(error ? 0 : size) + ";";
  };
  for (const auto& f : s.frames) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f,", f.stamp);
    identity += stamp;
    add_file(f.image);
    if (!f.depth.empty()) add_file(f.depth);
    if (!f.right.empty()) add_file(f.right);
  }
  for (size_t c = 0; c < s.classes.size(); ++c) {
    identity += "#" + s.classes[c];
    if (s.mask_source != MaskSource::kClassFiles) continue;
    for (const auto& file : s.mask_files[c]) {
      if (file.empty())
        identity += "-;";
      else
        add_file(file);
    }
  }
  for (const auto& file : s.label_files) {
    if (!file.empty()) add_file(file);
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx",
                static_cast<unsigned long long>(StableHash(identity)));
  return text;
}

PreparedSequence Prepare(Sequence sequence, const FarmConfig& config, const std::string& database,
                         bool progress) {
  PreparedSequence p;
  p.mode = config.mode.empty() ? sequence.default_mode : ParseSensorMode(config.mode);
  CheckSequence(sequence, config, p.mode);
  p.lambda = ScoringOptions::For(sequence, p.mode, config.lambda).lambda;
  p.data_hash = DataHash(sequence);
  if (config.backend == "orbvo") {
    p.cache_path = BuildFeatureCache(sequence, p.mode, p.data_hash, database, progress);
  } else {
    CheckImages(sequence);
  }
  p.sequence = std::move(sequence);
  return p;
}

}  // namespace maskfarm
