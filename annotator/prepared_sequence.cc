#include "annotator/prepared_sequence.h"

#include "annotator/file_digests.h"
#include "annotator/progress.h"
#include "annotator/run_scoring.h"
#include "core/content_hash.h"
#include "dataset/frame_image.h"
#include "dataset/stereo_rectification.h"
#include "orbvo/feature_cache.h"

#include <opencv2/imgcodecs.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

void CheckForConfig(const Sequence& s, const FarmConfig& config) {
  const SensorMode mode = config.mode.empty() ? s.default_mode : ParseSensorMode(config.mode);
  if (s.Classes() == 0) {
    throw std::runtime_error(s.root +
                             ": no semantic masks (masks/<class>/ or labels/ with classes.json)");
  }
  if (s.Classes() > 32) throw std::runtime_error(s.root + ": more than 32 classes");
  if (s.groundtruth.empty())
    throw std::runtime_error(s.root + ": no ground truth to score runs against");
  // An unrectified pair (EuRoC) has stereo once Prepare rectified it.
  if (!s.Supports(mode) && !(mode == SensorMode::kStereo && s.rig)) {
    throw std::runtime_error(s.root + ": the sequence has no " + SensorModeName(mode) + " data");
  }
  if (s.Frames() < std::min(config.k0, config.k1)) {
    throw std::runtime_error(
        s.root + ": " + std::to_string(s.Frames()) + " frames, fewer than min(k0, k1) = " +
        std::to_string(std::min(config.k0, config.k1)) + ": no temporal mask satisfies k0/k1");
  }
}

namespace {

// Decodes every image once (in parallel): a corrupt file stops the job before it starts. The
// masks are not decoded again: every job reaches here through maskfarm check (ChooseSequences),
// which decoded each of them.
void CheckImages(const Sequence& s) {
  tbb::parallel_for(0, s.Frames(), [&](int f) {
    const auto& frame = s.frames[static_cast<size_t>(f)];
    for (const std::string* path : {&frame.image, &frame.depth, &frame.right}) {
      if (!path->empty()) ReadFrameImage(*path, cv::IMREAD_UNCHANGED, s.calibration);
    }
  });
}

// A sequence's name as the start of a derived file's name: as it is when short, else its first 64
// bytes and a digest of the whole (a file name holds at most 255 bytes, and the name is followed
// by keys and hashes). A name below the dataset folder ("2023/seq01") has its slashes as '+'.
std::string FileStem(const std::string& sequence) {
  std::string stem = sequence;
  std::replace(stem.begin(), stem.end(), '/', '+');
  if (stem.size() <= 80) return stem;
  ContentHash digest;
  digest.Add(sequence);
  return stem.substr(0, 64) + "~" + digest.Hex().substr(0, 12);
}

// The feature cache is derived data, keyed by the content it was built from.
std::string BuildFeatureCache(const Sequence& sequence, SensorMode mode,
                              FeatureCacheOptions::Extractor extractor, const std::string& hash,
                              const std::string& cache_dir, bool show_progress) {
  const fs::path dir = fs::absolute(cache_dir).lexically_normal();
  fs::create_directories(dir);
  FeatureCacheOptions options;
  options.mode = mode;
  options.extractor = extractor;
  const std::string path =
      (dir / (FileStem(sequence.name) + "-" + options.Key() + "-" + hash + ".features")).string();
  if (fs::exists(path)) return path;
  Progress progress("features " + sequence.name, sequence.Frames(), show_progress);
  FeatureCache::Build(sequence, options, [&](int done, int) { progress.Update(done); }).Save(path);
  progress.Finish();
  return path;
}

}  // namespace

void RemoveDerivedFiles(const std::string& database, const std::string& sequence) {
  const fs::path work(WorkDir(database));
  std::error_code ignored;
  fs::remove_all(work / sequence, ignored);
  if (!fs::is_directory(work / "cache")) return;
  for (const auto& entry : fs::directory_iterator(work / "cache")) {
    const std::string name = entry.path().filename().string();
    for (const auto& [mode, mode_name] : kSensorModeNames) {
      if (name.rfind(FileStem(sequence) + "-" + mode_name + "-", 0) == 0) fs::remove(entry.path(), ignored);
    }
  }
}

std::string WorkDir(const std::string& database) {
  // Absolute: workers and external SLAMs run in other working directories.
  return fs::absolute(database).lexically_normal().string() + ".work";
}

std::string DefaultCacheDir(const std::string& database) {
  return (fs::path(WorkDir(database)) / "cache").string();
}

// One memo per sequence folder, beside the feature caches (shared by a chain's shards).
std::string DigestMemoPath(const std::string& memo_dir, const Sequence& s) {
  ContentHash root;
  root.Add(fs::absolute(s.root).lexically_normal().string());
  return (fs::path(memo_dir) / ("digests-" + FileStem(s.name) + "-" + root.Hex().substr(0, 8) + ".txt")).string();
}

std::string DataHash(const Sequence& s) { return DataHash(s, ""); }

std::string DataHash(const Sequence& s, const std::string& memo_dir) {
  // Every file a run reads, by content (in parallel: this is most of the input's bytes).
  std::vector<std::string> files;
  for (const auto& f : s.frames) {
    for (const std::string* path : {&f.image, &f.depth, &f.right}) {
      if (!path->empty()) files.push_back(*path);
    }
  }
  for (const auto& column : s.mask_files) {
    for (const auto& file : column) files.push_back(file);  // empty: no mask for that frame
  }
  for (const auto& file : s.label_files) files.push_back(file);
  files.push_back(s.groundtruth);
  files.push_back(s.oracle);
  files.push_back(s.groundtruth_times);
  FileDigests memo(memo_dir.empty() ? "" : DigestMemoPath(memo_dir, s));
  const std::vector<uint64_t> digests = memo.Of(files);
  memo.Save();
  ContentHash all;
  all.Add("maskfarm-data-2|" + s.name + "|" + LayoutName(s.layout) + "|");
  const Calibration& c = s.calibration;
  char numbers[256];
  std::snprintf(numbers, sizeof numbers, "%d %d %.17g %.17g %.17g %.17g %.17g %.17g|", c.width,
                c.height, c.fx, c.fy, c.cx, c.cy, c.depth_factor, c.baseline);
  all.Add(numbers);
  for (double d : c.distortion) all.Add(std::to_string(d));
  // Only when there is one: the hashes of sequences without it stay what they were.
  if (s.groundtruth_to_camera) {
    all.Add("T_BS|");
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) all.Add(std::to_string(s.groundtruth_to_camera->matrix()(i, j)));
    }
  }
  for (const auto& f : s.frames) all.Add(std::to_string(f.stamp));
  for (const auto& name : s.classes) all.Add(name + "|");
  for (size_t i = 0; i < files.size(); ++i) {
    all.Add(fs::path(files[i]).filename().string() + "|");
    all.Add(digests[i]);
  }
  return all.Hex();
}

PreparedSequence Prepare(Sequence sequence, const FarmConfig& config, const std::string& cache_dir,
                         bool progress) {
  PreparedSequence p;
  p.mode = config.mode.empty() ? sequence.default_mode : ParseSensorMode(config.mode);
  for (const auto& f : sequence.frames) p.recorded_images.push_back(f.image);
  if (p.mode == SensorMode::kStereo && sequence.rig) {
    p.data_hash = DataHash(sequence, cache_dir);  // the recording's identity, not its rectified copy's
    p.rectified_dir = (fs::absolute(cache_dir) / ("rectified-" + FileStem(sequence.name) + "-" + p.data_hash)).lexically_normal().string();
    sequence = RectifyStereo(sequence, p.rectified_dir);
  }
  CheckForConfig(sequence, config);
  p.lambda = ScoringOptions::For(sequence, p.mode, config.lambda).lambda;
  if (p.data_hash.empty()) p.data_hash = DataHash(sequence, cache_dir);
  if (!sequence.oracle.empty()) p.oracle = ReadOracle(sequence);
  if (config.backend == "orbvo") {
    p.cache_path = BuildFeatureCache(sequence, p.mode, ParseExtractor(config.extractor),
                                     p.data_hash, cache_dir, progress);
  } else {
    CheckImages(sequence);
  }
  p.sequence = std::move(sequence);
  return p;
}

}  // namespace maskfarm
