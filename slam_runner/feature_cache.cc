#include "slam_runner/feature_cache.h"

#include "core/atomic_file.h"
#include "core/content_hash.h"
#include "core/image_file.h"
#include "dataset/frame_image.h"
#include "dataset/semantic_masks.h"
#include "slam_runner/hamming.h"
#include "slam_runner/image_grid.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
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

constexpr char kMagic[8] = {'M', 'F', 'F', 'C', 'A', 'C', 'H', '1'};

struct Header {
  char magic[8];
  uint32_t frames;
  int32_t grid_cols, grid_rows, levels, mode;
  uint32_t reserved;
  double scale_factor;
};

// One frame's pool while it is being built.
struct Pool {
  std::vector<float> x, y, depth;
  std::vector<uint32_t> classes;
  std::vector<uint16_t> cell;
  std::vector<uint8_t> octave;
  cv::Mat descriptors;
};

size_t Align(size_t n) { return (n + 7) & ~size_t{7}; }

// Serialised size of a frame block: count, then arrays, each 8-byte aligned.
size_t BlockSize(size_t n) {
  return Align(sizeof(uint32_t)) + 4 * Align(4 * n) + Align(2 * n) + Align(n) + Align(32 * n);
}

void WriteBlock(const Pool& pool, uint8_t* out) {
  const auto n = static_cast<uint32_t>(pool.x.size());
  std::memset(out, 0, BlockSize(n));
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
  put(pool.descriptors.data, 32 * static_cast<size_t>(n));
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
  f.descriptors = take(32 * n);
  return f;
}

// ORB keypoints kept per grid cell (the strongest `pool_per_cell`), with descriptors; sorted by
// cell, then by decreasing response.
void DetectPool(const cv::Mat& gray, const FeatureCacheOptions& o, int cols, int rows,
                std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors) {
  auto orb = cv::ORB::create(cols * rows * o.pool_per_cell * 3, static_cast<float>(o.scale_factor),
                             o.levels, 19, 0, 2, cv::ORB::HARRIS_SCORE, 31, o.fast_threshold);
  std::vector<cv::KeyPoint> detected;
  orb->detect(gray, detected);
  for (auto& k : detected) k.class_id = GridCell(k.pt.x, k.pt.y, o.cell_size, cols, rows);
  std::sort(detected.begin(), detected.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    if (a.class_id != b.class_id) return a.class_id < b.class_id;
    if (a.response != b.response) return a.response > b.response;
    return std::tie(a.pt.y, a.pt.x, a.octave) < std::tie(b.pt.y, b.pt.x, b.octave);
  });
  keypoints.clear();
  int current = -1, kept = 0;
  for (const auto& k : detected) {
    if (k.class_id != current) {
      current = k.class_id;
      kept = 0;
    }
    if (kept++ < o.pool_per_cell) keypoints.push_back(k);
  }
  orb->compute(gray, keypoints, descriptors);  // may drop a keypoint too close to the border
  // OpenCV reports a level-l keypoint at x_l * s_l, but its pyramid maps pixel centres, so the
  // level-0 position is (x_l + 0.5) s_l - 0.5: without this, coarse-level features sit up to half a
  // pixel off, and RGB-D depth is read at the wrong place.
  for (auto& k : keypoints) {
    const float shift = 0.5f * (static_cast<float>(std::pow(o.scale_factor, k.octave)) - 1.0f);
    k.pt.x += shift;
    k.pt.y += shift;
  }
}

// Depth from a rectified stereo pair: each left keypoint is matched along its row (within the
// pyramid's scale) against the right pool; depth = fx * baseline / disparity.
// Sub-pixel right-image position of a left patch: SAD of an 11x11 window around the matched
// position, then a parabola through the best shift and its neighbours (as ORB-SLAM2 refines its
// stereo matches). Returns a negative value when the window leaves the image.
double RefineDisparity(const cv::Mat& left, const cv::Mat& right, int xl, int y, int xr) {
  constexpr int kHalf = 5, kShift = 3;
  if (y - kHalf < 0 || y + kHalf >= left.rows || xl - kHalf < 0 || xl + kHalf >= left.cols ||
      xr - kHalf - kShift < 0 || xr + kHalf + kShift >= right.cols) {
    return -1.0;
  }
  int sad[2 * kShift + 1];
  for (int s = -kShift; s <= kShift; ++s) {
    int total = 0;
    for (int j = -kHalf; j <= kHalf; ++j) {
      const uint8_t* l = left.ptr<uint8_t>(y + j) + xl - kHalf;
      const uint8_t* r = right.ptr<uint8_t>(y + j) + xr + s - kHalf;
      for (int i = 0; i <= 2 * kHalf; ++i) total += std::abs(static_cast<int>(l[i]) - static_cast<int>(r[i]));
    }
    sad[s + kShift] = total;
  }
  const int best = static_cast<int>(std::min_element(sad, sad + 2 * kShift + 1) - sad);
  if (best == 0 || best == 2 * kShift) return -1.0;  // the minimum is at the edge: unreliable
  const double a = sad[best - 1], b = sad[best], c = sad[best + 1];
  const double denominator = 2.0 * (a - 2.0 * b + c);
  const double delta = denominator > 0 ? (a - c) / denominator : 0.0;
  if (std::abs(delta) > 1.0) return -1.0;
  return xr + (best - kShift) + delta;
}

std::vector<float> StereoDepth(const std::vector<cv::KeyPoint>& left, const cv::Mat& left_desc,
                               const cv::Mat& left_gray, const cv::Mat& right_gray,
                               const Sequence& sequence, const FeatureCacheOptions& o, int cols,
                               int rows) {
  std::vector<cv::KeyPoint> right;
  cv::Mat right_desc;
  DetectPool(right_gray, o, cols, rows, right, right_desc);
  const Calibration& c = sequence.calibration;
  const double max_disparity = c.fx * c.baseline / 0.2;
  std::vector<std::vector<int>> by_row(static_cast<size_t>(right_gray.rows));
  for (size_t j = 0; j < right.size(); ++j) {
    by_row[static_cast<size_t>(std::clamp(static_cast<int>(std::lround(right[j].pt.y)), 0,
                                          right_gray.rows - 1))]
        .push_back(static_cast<int>(j));
  }
  std::vector<float> depth(left.size(), 0.0f);
  for (size_t i = 0; i < left.size(); ++i) {
    const auto& k = left[i];
    const int band = static_cast<int>(std::ceil(2.0 * std::pow(o.scale_factor, k.octave)));
    BestTwoMatches match;
    const int row = static_cast<int>(std::lround(k.pt.y));
    for (int r = std::max(0, row - band); r <= std::min(right_gray.rows - 1, row + band); ++r) {
      for (int j : by_row[static_cast<size_t>(r)]) {
        const auto& q = right[static_cast<size_t>(j)];
        const double disparity = k.pt.x - q.pt.x;
        if (disparity < 0.5 || disparity > max_disparity || std::abs(q.octave - k.octave) > 1) continue;
        match.Offer(HammingDistance(left_desc.ptr<uint8_t>(static_cast<int>(i)), right_desc.ptr<uint8_t>(j)),
                    static_cast<uint32_t>(j));
      }
    }
    if (match.Accept(49, 0.9)) {
      const int xl = static_cast<int>(std::lround(k.pt.x));
      const double xr = RefineDisparity(left_gray, right_gray, xl, row,
                                        static_cast<int>(std::lround(right[match.index].pt.x)));
      const double disparity = xl - xr;
      if (xr < 0 || disparity < 0.5) continue;
      const double z = c.fx * c.baseline / disparity;
      if (z < o.max_depth) depth[i] = static_cast<float>(z);
    }
  }
  return depth;
}

// Depth of a keypoint from a depth image, or 0. With skip_depth_edges, a keypoint on a depth edge
// (a silhouette corner, the commonest corner of all) gets none: its patch straddles two surfaces,
// and whichever depth the centre pixel reads, the point does not move like it in the next frames.
float DepthAt(const cv::Mat& depth, const cv::KeyPoint& k, double factor, const FeatureCacheOptions& o) {
  const int x = static_cast<int>(std::lround(k.pt.x)), y = static_cast<int>(std::lround(k.pt.y));
  const int r = static_cast<int>(std::ceil(2.0 * std::pow(o.scale_factor, k.octave)));
  const uint16_t centre = depth.at<uint16_t>(y, x);
  if (centre == 0 || centre / factor >= o.max_depth) return 0.0f;
  if (!o.skip_depth_edges) return static_cast<float>(centre / factor);
  uint16_t lo = centre, hi = centre;
  for (int v = std::max(0, y - r); v <= std::min(depth.rows - 1, y + r); ++v) {
    const uint16_t* row = depth.ptr<uint16_t>(v);
    for (int u = std::max(0, x - r); u <= std::min(depth.cols - 1, x + r); ++u) {
      if (row[u] == 0) return 0.0f;
      lo = std::min(lo, row[u]);
      hi = std::max(hi, row[u]);
    }
  }
  if (hi - lo > 0.02 * centre + 0.01 * factor) return 0.0f;
  return static_cast<float>(centre / factor);
}

Pool BuildPool(const Sequence& sequence, int f, const FeatureCacheOptions& o, int cols, int rows) {
  const SequenceFrame& frame = sequence.frames[static_cast<size_t>(f)];
  const Calibration& c = sequence.calibration;
  const cv::Mat gray = ReadFrameImage(frame.image, cv::IMREAD_GRAYSCALE, c);
  std::vector<cv::KeyPoint> keypoints;
  Pool pool;
  DetectPool(gray, o, cols, rows, keypoints, pool.descriptors);
  const size_t n = keypoints.size();
  if (pool.descriptors.empty()) pool.descriptors = cv::Mat(0, 32, CV_8U);

  pool.depth.assign(n, 0.0f);
  if (o.mode == SensorMode::kRgbd) {
    const cv::Mat depth = ReadImageFile(frame.depth, cv::IMREAD_UNCHANGED);
    if (depth.empty()) throw std::runtime_error(frame.depth + ": missing or unreadable depth image");
    if (depth.size() != gray.size() || depth.type() != CV_16U) {
      throw std::runtime_error(frame.depth + ": depth must be a 16-bit " +
                               std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
                               " PNG");
    }
    for (size_t i = 0; i < n; ++i) {
      pool.depth[i] = DepthAt(depth, keypoints[i], c.depth_factor, o);
    }
  } else if (o.mode == SensorMode::kStereo) {
    pool.depth = StereoDepth(keypoints, pool.descriptors, gray, ReadFrameImage(frame.right, cv::IMREAD_GRAYSCALE, c), sequence,
                             o, cols, rows);
  }

  pool.classes.assign(n, 0u);
  const cv::Mat kernel = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * o.mask_margin + 1, 2 * o.mask_margin + 1));
  for (int cls = 0; cls < sequence.Classes(); ++cls) {
    cv::Mat mask = LoadClassMask(sequence, f, cls);
    if (mask.empty()) continue;
    if (o.mask_margin > 0) cv::dilate(mask, mask, kernel);
    for (size_t i = 0; i < n; ++i) {
      if (mask.at<uint8_t>(static_cast<int>(std::lround(keypoints[i].pt.y)),
                           static_cast<int>(std::lround(keypoints[i].pt.x)))) {
        pool.classes[i] |= 1u << cls;
      }
    }
  }

  std::vector<cv::Point2f> points;
  for (const auto& k : keypoints) points.push_back(k.pt);
  if (!c.distortion.empty() && !points.empty()) {
    const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    cv::undistortPoints(std::vector<cv::Point2f>(points), points, K, c.distortion, cv::noArray(), K);
  }
  for (size_t i = 0; i < n; ++i) {
    pool.x.push_back(points[i].x);
    pool.y.push_back(points[i].y);
    pool.cell.push_back(static_cast<uint16_t>(keypoints[i].class_id));
    pool.octave.push_back(static_cast<uint8_t>(keypoints[i].octave));
  }
  return pool;
}

}  // namespace

void FeatureCacheOptions::Check() const {
  if (cell_size < 8) throw std::invalid_argument("feature cache cell_size must be >= 8");
  if (pool_per_cell < 1) throw std::invalid_argument("feature cache pool_per_cell must be >= 1");
  if (levels < 1 || levels > 8) throw std::invalid_argument("feature cache levels must be 1..8");
  if (!(scale_factor > 1.0)) throw std::invalid_argument("feature cache scale_factor must be > 1");
  if (mask_margin < 0) throw std::invalid_argument("feature cache mask_margin must be >= 0");
}

std::string FeatureCacheOptions::Key() const {
  char key[160];
  // The depth-edge rule is always in the key: caches made before it was an option skipped edges
  // and must not be taken for caches that do not.
  std::snprintf(key, sizeof key, "%.8s-c%dp%dl%ds%.17gf%dm%dd%.17ge%d-%s", kMagic, cell_size,
                pool_per_cell, levels, scale_factor, fast_threshold, mask_margin, max_depth,
                skip_depth_edges ? 1 : 0, SensorModeName(mode).c_str());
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
  cache.levels_ = options.levels;
  cache.scale_factor_ = options.scale_factor;
  cache.mode_ = options.mode;
  const int frames = sequence.Frames();
  std::vector<Pool> pools(static_cast<size_t>(frames));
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
        offsets[static_cast<size_t>(f)] + BlockSize(pools[static_cast<size_t>(f)].x.size());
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
  std::vector<uint64_t> offsets(header.frames + 1);
  if (Align(sizeof(Header)) + 8 * offsets.size() > size_) {
    throw std::runtime_error("feature cache: truncated file");
  }
  std::memcpy(offsets.data(), data_ + Align(sizeof(Header)), 8 * offsets.size());
  if (offsets.back() != size_) throw std::runtime_error("feature cache: truncated file");
  frames_.clear();
  for (uint32_t f = 0; f < header.frames; ++f) frames_.push_back(ReadBlock(data_ + offsets[f]));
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
