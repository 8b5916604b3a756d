#pragma once
// The per-frame feature pool of a sequence, computed once and shared by every run: ORB keypoints
// (orbvo's pool spread over a grid, or what ORB-SLAM2's extractor keeps under each set of masked
// classes), their descriptors, depth (RGB-D, or stereo matching) and which classes' semantic masks
// cover them. A run only selects from the pool, so it never detects or describes.

#include "dataset/sequence.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace maskfarm {

struct CornerCount;

struct FeatureCacheOptions {
  int cell_size = 40;          // grid cell, pixels
  int pool_per_cell = 12;      // strongest keypoints kept per cell
  int levels = 4;              // ORB pyramid levels
  double scale_factor = 1.2;
  int fast_threshold = 10;     // low, so that weak textures still give some corners
  int mask_margin = 4;         // dilation of semantic masks, pixels (the ORB patch spills over)
  double max_depth = 10.0;     // metres; farther depth readings are ignored
  // RGB-D: no depth for a keypoint whose patch straddles a depth edge (orbvo before 2026-12). Off
  // by default: ORB-SLAM2 reads the depth at the keypoint, and a border of background seen past a
  // close object is mostly such corners (docs/orbvo.md).
  bool skip_depth_edges = false;
  SensorMode mode = SensorMode::kRgbd;
  // The front end the cache holds (docs/orbvo.md, "ORB-SLAM2's extractor"):
  //   kPool: orbvo's pool, the strongest pool_per_cell of OpenCV's ORB per cell over `levels`
  //     levels, from which a run selects its budget outside the applied masks
  //     (feature_selection.h);
  //   kOrbSlam2: ORB-SLAM2's extractor, run for every set of the classes covering the frame
  //     (orbslam2_extractor.h), and a run takes what it kept under the frame's applied classes:
  //     8 levels of scale 1.2, orbslam2_features a frame; levels, scale_factor, cell_size,
  //     pool_per_cell, fast_threshold and the run's budget do not apply. Classes are masked as
  //     given: mask_margin dilates them only for `classes`.
  enum class Extractor { kPool, kOrbSlam2 };
  Extractor extractor = Extractor::kPool;
  int orbslam2_features = 1000;  // kOrbSlam2: ORBextractor.nFeatures, as in the kit's settings

  void Check() const;  // throws std::invalid_argument
  // Everything that shapes a cache built with these options, and the cache's format version: part
  // of a cache file's name, so a cache is never reused across a change of either.
  std::string Key() const;
};

// "pool" or "orbslam2"; ParseExtractor throws std::invalid_argument for any other name.
FeatureCacheOptions::Extractor ParseExtractor(const std::string& name);
std::string ExtractorName(FeatureCacheOptions::Extractor extractor);

// A frame's pool, sorted by grid cell and, within a cell, by decreasing response (ORB-SLAM2's
// extractor's: by pyramid level). Views into the cache's storage (owned or memory-mapped).
struct FrameFeatures {
  uint32_t count = 0;
  const float* x = nullptr;  // pixel coordinates, undistorted
  const float* y = nullptr;
  const float* depth = nullptr;      // metres, 0 = none
  const uint32_t* classes = nullptr;  // bit c: covered by class c's (dilated) mask
  const uint16_t* cell = nullptr;     // grid cell index
  const uint8_t* octave = nullptr;
  const float* angle = nullptr;  // ORB orientation, degrees in [0, 360) (ORB-SLAM2's KeyPoint::angle)
  const uint8_t* descriptors = nullptr;  // count x 32 bytes
  // ORB-SLAM2's extractor's corners, counted by level and covering classes (orbslam2_keypoints.h).
  uint32_t corner_counts = 0;
  const CornerCount* corners = nullptr;
  uint32_t present = 0;  // the classes covering a corner: those of `corners`
  // ORB-SLAM2's extractor only (null for a pool): per feature, the sets of masked classes it is
  // kept in, numbered over `present` (orbslam2_extractor.h: MaskedSet).
  const uint16_t* kept_in = nullptr;

  const uint8_t* Descriptor(uint32_t i) const { return descriptors + 32 * static_cast<size_t>(i); }
};

class FeatureCache {
 public:
  using Progress = std::function<void(int done, int total)>;

  // Detects and describes every frame (TBB, parallel over frames; the result does not depend on
  // the thread count). Throws std::runtime_error naming the file for a missing or corrupt image,
  // depth or mask, or a size mismatch.
  static FeatureCache Build(const Sequence& sequence, const FeatureCacheOptions& options,
                            const Progress& progress = {});
  // Maps a cache file written by Save (read-only, shared between processes by the page cache).
  static FeatureCache Load(const std::string& path);
  void Save(const std::string& path) const;  // atomic: written beside, then renamed

  int Frames() const { return static_cast<int>(frames_.size()); }
  const FrameFeatures& Frame(int f) const { return frames_[static_cast<size_t>(f)]; }
  int GridColumns() const { return grid_cols_; }
  int GridRows() const { return grid_rows_; }
  int Cells() const { return grid_cols_ * grid_rows_; }
  int Levels() const { return levels_; }
  double ScaleFactor() const { return scale_factor_; }
  SensorMode Mode() const { return mode_; }
  FeatureCacheOptions::Extractor Extractor() const { return extractor_; }
  size_t Bytes() const { return size_; }

  FeatureCache() = default;
  FeatureCache(FeatureCache&&) noexcept;
  FeatureCache& operator=(FeatureCache&&) noexcept;
  ~FeatureCache();

 private:
  void Index();  // frames_ from the storage

  std::vector<uint8_t> owned_;
  void* mapped_ = nullptr;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  std::vector<FrameFeatures> frames_;
  int grid_cols_ = 0, grid_rows_ = 0, levels_ = 0;
  double scale_factor_ = 1.2;
  SensorMode mode_ = SensorMode::kRgbd;
  FeatureCacheOptions::Extractor extractor_ = FeatureCacheOptions::Extractor::kPool;
};

}  // namespace maskfarm
