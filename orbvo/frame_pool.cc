#include "orbvo/frame_pool.h"

#include "core/image_file.h"
#include "dataset/frame_image.h"
#include "dataset/semantic_masks.h"
#include "orbvo/image_grid.h"
#include "orbvo/orbslam2_extractor.h"
#include "orbvo/stereo_matching.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

namespace maskfarm {

namespace {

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

// ORB-SLAM2's extractor's keypoints for every set of masked classes (orbslam2_extractor.h), with
// OpenCV's ORB descriptors of them, and the classes covering its corners.
void DetectOrbSlam2(const cv::Mat& gray, const std::vector<cv::Mat>& masks,
                    const FeatureCacheOptions& o, const std::string& name,
                    std::vector<cv::KeyPoint>& keypoints, FramePool& pool,
                    std::vector<std::vector<uint32_t>>& corner_classes) {
  OrbSlam2Extraction extraction = ExtractOrbSlam2(gray, masks, o.orbslam2_features, name);
  keypoints = extraction.keypoints;
  for (size_t i = 0; i < keypoints.size(); ++i) keypoints[i].class_id = static_cast<int>(i);
  auto orb = cv::ORB::create(o.orbslam2_features, kOrbSlam2ScaleFactor, kOrbSlam2Levels, 19, 0, 2,
                             cv::ORB::HARRIS_SCORE, 31, 20);
  orb->compute(gray, keypoints, pool.descriptors);  // drops a keypoint too close to the border
  for (const cv::KeyPoint& k : keypoints) {
    pool.kept_in.push_back(extraction.kept_in[static_cast<size_t>(k.class_id)]);
  }
  corner_classes = std::move(extraction.corner_classes);
}

}  // namespace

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

FramePool BuildPool(const Sequence& sequence, int f, const FeatureCacheOptions& o, int cols, int rows) {
  const SequenceFrame& frame = sequence.frames[static_cast<size_t>(f)];
  const Calibration& c = sequence.calibration;
  const cv::Mat gray = ReadFrameImage(frame.image, cv::IMREAD_GRAYSCALE, c);
  std::vector<cv::Mat> masks;
  for (int cls = 0; cls < sequence.Classes(); ++cls) {
    masks.push_back(LoadClassMask(sequence, f, cls));
  }
  std::vector<cv::KeyPoint> keypoints;
  FramePool pool;
  // ORB-SLAM2's extractor's corners, per level, by the classes covering them: only a map started
  // from depth reads them with the pool (ORB-SLAM2's StereoInitialization), so none for monocular.
  std::vector<std::vector<uint32_t>> corner_classes;
  if (o.extractor == FeatureCacheOptions::Extractor::kOrbSlam2) {
    DetectOrbSlam2(gray, masks, o, frame.image, keypoints, pool, corner_classes);
  } else {
    DetectPool(gray, o, cols, rows, keypoints, pool.descriptors);
    if (o.mode != SensorMode::kMono) {
      corner_classes = ClassesOfCorners(DetectOrbSlam2LevelCorners(gray), masks);
    }
  }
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
    if (masks[static_cast<size_t>(cls)].empty()) continue;
    // The margin is orbvo's, for its features' patches.
    cv::Mat mask;
    if (o.mask_margin > 0) {
      cv::dilate(masks[static_cast<size_t>(cls)], mask, kernel);
    } else {
      mask = masks[static_cast<size_t>(cls)];
    }
    for (size_t i = 0; i < n; ++i) {
      if (mask.at<uint8_t>(static_cast<int>(std::lround(keypoints[i].pt.y)),
                           static_cast<int>(std::lround(keypoints[i].pt.x)))) {
        pool.classes[i] |= 1u << cls;
      }
    }
  }
  pool.corners = CountCorners(corner_classes);

  std::vector<cv::Point2f> points;
  for (const auto& k : keypoints) points.push_back(k.pt);
  if (!c.distortion.empty() && !points.empty()) {
    const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    cv::undistortPoints(std::vector<cv::Point2f>(points), points, K, c.distortion, cv::noArray(), K);
  }
  for (size_t i = 0; i < n; ++i) {
    pool.x.push_back(points[i].x);
    pool.y.push_back(points[i].y);
    pool.cell.push_back(static_cast<uint16_t>(
        o.extractor == FeatureCacheOptions::Extractor::kOrbSlam2
            ? GridCell(keypoints[i].pt.x, keypoints[i].pt.y, o.cell_size, cols, rows)
            : keypoints[i].class_id));
    pool.octave.push_back(static_cast<uint8_t>(keypoints[i].octave));
    pool.angle.push_back(keypoints[i].angle);
  }
  return pool;
}

}  // namespace maskfarm
