#include "orbvo/feature_cache.h"

#include "core/atomic_file.h"
#include "core/content_hash.h"
#include "orbvo/frame_pool.h"
#include "orbvo/image_grid.h"
#include "orbvo/orbslam2_extractor.h"

#include <tbb/parallel_for.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>

namespace maskfarm {

namespace {

constexpr char kMagic[8] = {'M', 'F', 'F', 'C', 'A', 'C', 'H', '5'};

struct Header {
  char magic[8];
  uint32_t frames;
  int32_t grid_cols, grid_rows, levels, mode;
  uint32_t extractor;  // FeatureCacheOptions::Extractor
  double scale_factor;
};


size_t Align(size_t n) { return (n + 7) & ~size_t{7}; }

// Serialised size of a frame block: the feature count, the arrays, each 8-byte aligned, then the
// count of corner counts and those.
size_t BlockSize(size_t n, size_t corners) {
  return Align(sizeof(uint32_t)) + 5 * Align(4 * n) + 2 * Align(2 * n) + Align(n) + Align(32 * n) +
         Align(sizeof(uint32_t)) + Align(sizeof(CornerCount) * corners);
}

size_t BlockSize(const FramePool& pool) { return BlockSize(pool.x.size(), pool.corners.size()); }

void WriteBlock(const FramePool& pool, uint8_t* out) {
  const auto n = static_cast<uint32_t>(pool.x.size());
  std::memset(out, 0, BlockSize(pool));
  std::memcpy(out, &n, sizeof n);
  uint8_t* p = out + Align(sizeof(uint32_t));
  auto put = [&](const void* src, size_t bytes) {
    if (bytes) std::memcpy(p, src, bytes);
    p += Align(bytes);
  };
  put(pool.x.data(), 4 * n);
  put(pool.y.data(), 4 * n);
  put(pool.depth.data(), 4 * n);
  put(pool.classes.data(), 4 * n);
  put(pool.cell.data(), 2 * n);
  put(pool.octave.data(), n);
  put(pool.angle.data(), 4 * n);
  if (pool.kept_in.empty()) {
    p += Align(2 * static_cast<size_t>(n));  // a pool's: zeros
  } else {
    put(pool.kept_in.data(), 2 * static_cast<size_t>(n));
  }
  put(pool.descriptors.data, 32 * static_cast<size_t>(n));
  const auto corners = static_cast<uint32_t>(pool.corners.size());
  put(&corners, sizeof corners);
  put(pool.corners.data(), sizeof(CornerCount) * corners);
}

FrameFeatures ReadBlock(const uint8_t* block) {
  FrameFeatures f;
  std::memcpy(&f.count, block, sizeof f.count);
  const size_t n = f.count;
  const uint8_t* p = block + Align(sizeof(uint32_t));
  auto take = [&](size_t bytes) {
    const uint8_t* here = p;
    p += Align(bytes);
    return here;
  };
  f.x = reinterpret_cast<const float*>(take(4 * n));
  f.y = reinterpret_cast<const float*>(take(4 * n));
  f.depth = reinterpret_cast<const float*>(take(4 * n));
  f.classes = reinterpret_cast<const uint32_t*>(take(4 * n));
  f.cell = reinterpret_cast<const uint16_t*>(take(2 * n));
  f.octave = take(n);
  f.angle = reinterpret_cast<const float*>(take(4 * n));
  f.kept_in = reinterpret_cast<const uint16_t*>(take(2 * n));
  f.descriptors = take(32 * n);
  std::memcpy(&f.corner_counts, take(sizeof f.corner_counts), sizeof f.corner_counts);
  f.corners = reinterpret_cast<const CornerCount*>(take(sizeof(CornerCount) * f.corner_counts));
  for (uint32_t k = 0; k < f.corner_counts; ++k) f.present |= f.corners[k].classes;
  return f;
}

}  // namespace

FeatureCacheOptions::Extractor ParseExtractor(const std::string& name) {
  if (name == "pool") return FeatureCacheOptions::Extractor::kPool;
  if (name == "orbslam2") return FeatureCacheOptions::Extractor::kOrbSlam2;
  throw std::invalid_argument("unknown extractor '" + name + "' (pool or orbslam2)");
}

std::string ExtractorName(FeatureCacheOptions::Extractor extractor) {
  return extractor == FeatureCacheOptions::Extractor::kOrbSlam2 ? "orbslam2" : "pool";
}

void FeatureCacheOptions::Check() const {
  if (cell_size < 8) throw std::invalid_argument("feature cache cell_size must be >= 8");
  if (pool_per_cell < 1) throw std::invalid_argument("feature cache pool_per_cell must be >= 1");
  if (levels < 1 || levels > 8) throw std::invalid_argument("feature cache levels must be 1..8");
  if (!(scale_factor > 1.0)) throw std::invalid_argument("feature cache scale_factor must be > 1");
  if (mask_margin < 0) throw std::invalid_argument("feature cache mask_margin must be >= 0");
  if (orbslam2_features < 1) {
    throw std::invalid_argument("feature cache orbslam2_features must be >= 1");
  }
}

std::string FeatureCacheOptions::Key() const {
  char key[160];
  // The depth-edge rule is always in the key: caches made before it was an option skipped edges
  // and must not be taken for caches that do not.
  std::snprintf(key, sizeof key, "%.8s-c%dp%dl%ds%.17gf%dm%dd%.17ge%d-%s-x%d", kMagic, cell_size,
                pool_per_cell, levels, scale_factor, fast_threshold, mask_margin, max_depth,
                skip_depth_edges ? 1 : 0, SensorModeName(mode).c_str(),
                extractor == Extractor::kOrbSlam2 ? orbslam2_features : 0);
  ContentHash hash;
  hash.Add(std::string(key));
  return SensorModeName(mode) + "-" + hash.Hex().substr(0, 8);
}

FeatureCache FeatureCache::Build(const Sequence& sequence, const FeatureCacheOptions& options,
                                 const Progress& progress) {
  options.Check();
  if (!sequence.Supports(options.mode)) {
    throw std::runtime_error(sequence.root + ": the sequence has no " +
                             SensorModeName(options.mode) + " data");
  }
  if (sequence.Classes() > 32) {
    throw std::runtime_error(sequence.root + ": more than 32 classes are not supported");
  }
  const Calibration& c = sequence.calibration;
  FeatureCache cache;
  cache.grid_cols_ = GridCells(c.width, options.cell_size);
  cache.grid_rows_ = GridCells(c.height, options.cell_size);
  const bool orbslam2 = options.extractor == FeatureCacheOptions::Extractor::kOrbSlam2;
  cache.levels_ = orbslam2 ? kOrbSlam2Levels : options.levels;
  cache.scale_factor_ = orbslam2 ? kOrbSlam2ScaleFactor : options.scale_factor;
  cache.extractor_ = options.extractor;
  cache.mode_ = options.mode;
  const int frames = sequence.Frames();
  std::vector<FramePool> pools(static_cast<size_t>(frames));
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  tbb::parallel_for(0, frames, [&](int f) {
    pools[static_cast<size_t>(f)] =
        BuildPool(sequence, f, options, cache.grid_cols_, cache.grid_rows_);
    const int finished = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(finished, frames);
    }
  });

  std::vector<uint64_t> offsets(static_cast<size_t>(frames) + 1);
  offsets[0] = Align(sizeof(Header)) + Align(8 * offsets.size());
  for (int f = 0; f < frames; ++f) {
    offsets[static_cast<size_t>(f) + 1] =
        offsets[static_cast<size_t>(f)] + BlockSize(pools[static_cast<size_t>(f)]);
  }
  cache.owned_.assign(offsets.back(), 0);
  Header header{};
  std::memcpy(header.magic, kMagic, sizeof kMagic);
  header.frames = static_cast<uint32_t>(frames);
  header.grid_cols = cache.grid_cols_;
  header.grid_rows = cache.grid_rows_;
  header.levels = cache.levels_;
  header.mode = static_cast<int32_t>(cache.mode_);
  header.scale_factor = cache.scale_factor_;
  header.extractor = static_cast<uint32_t>(cache.extractor_);
  std::memcpy(cache.owned_.data(), &header, sizeof header);
  std::memcpy(cache.owned_.data() + Align(sizeof(Header)), offsets.data(), 8 * offsets.size());
  tbb::parallel_for(0, frames, [&](int f) {
    WriteBlock(pools[static_cast<size_t>(f)], cache.owned_.data() + offsets[static_cast<size_t>(f)]);
  });
  cache.data_ = cache.owned_.data();
  cache.size_ = cache.owned_.size();
  cache.Index();
  return cache;
}

void FeatureCache::Index() {
  if (size_ < sizeof(Header)) throw std::runtime_error("feature cache: truncated file");
  Header header;
  std::memcpy(&header, data_, sizeof header);
  if (std::memcmp(header.magic, kMagic, sizeof kMagic) != 0) {
    throw std::runtime_error("feature cache: not a maskfarm feature cache (bad magic)");
  }
  grid_cols_ = header.grid_cols;
  grid_rows_ = header.grid_rows;
  levels_ = header.levels;
  mode_ = static_cast<SensorMode>(header.mode);
  scale_factor_ = header.scale_factor;
  if (header.extractor > static_cast<uint32_t>(FeatureCacheOptions::Extractor::kOrbSlam2)) {
    throw std::runtime_error("feature cache: unknown extractor " +
                             std::to_string(header.extractor));
  }
  extractor_ = static_cast<FeatureCacheOptions::Extractor>(header.extractor);
  std::vector<uint64_t> offsets(header.frames + 1);
  if (Align(sizeof(Header)) + 8 * offsets.size() > size_) {
    throw std::runtime_error("feature cache: truncated file");
  }
  std::memcpy(offsets.data(), data_ + Align(sizeof(Header)), 8 * offsets.size());
  if (offsets.back() != size_) throw std::runtime_error("feature cache: truncated file");
  frames_.clear();
  for (uint32_t f = 0; f < header.frames; ++f) {
    frames_.push_back(ReadBlock(data_ + offsets[f]));
    if (extractor_ == FeatureCacheOptions::Extractor::kPool) frames_.back().kept_in = nullptr;
  }
}

void FeatureCache::Save(const std::string& path) const {
  WriteFileAtomically(path, data_, size_);
}

FeatureCache FeatureCache::Load(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error(path + ": cannot open feature cache");
  struct stat st {};
  ::fstat(fd, &st);
  FeatureCache cache;
  cache.size_ = static_cast<size_t>(st.st_size);
  void* mapped = cache.size_ ? ::mmap(nullptr, cache.size_, PROT_READ, MAP_SHARED, fd, 0) : MAP_FAILED;
  ::close(fd);
  if (mapped == MAP_FAILED) throw std::runtime_error(path + ": cannot map feature cache");
  cache.mapped_ = mapped;
  cache.data_ = static_cast<const uint8_t*>(mapped);
  try {
    cache.Index();
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return cache;
}

FeatureCache::FeatureCache(FeatureCache&& other) noexcept { *this = std::move(other); }

FeatureCache& FeatureCache::operator=(FeatureCache&& other) noexcept {
  if (this == &other) return *this;
  if (mapped_) ::munmap(mapped_, size_);
  const bool owned = other.data_ == other.owned_.data();
  owned_ = std::move(other.owned_);
  mapped_ = other.mapped_;
  size_ = other.size_;
  data_ = owned ? owned_.data() : other.data_;
  grid_cols_ = other.grid_cols_;
  grid_rows_ = other.grid_rows_;
  levels_ = other.levels_;
  scale_factor_ = other.scale_factor_;
  mode_ = other.mode_;
  extractor_ = other.extractor_;
  // The views stay valid: a moved vector keeps its buffer, and a mapping does not move.
  frames_ = std::move(other.frames_);
  other.frames_.clear();
  other.mapped_ = nullptr;
  other.data_ = nullptr;
  other.size_ = 0;
  return *this;
}

FeatureCache::~FeatureCache() {
  if (mapped_) ::munmap(mapped_, size_);
}

}  // namespace maskfarm
