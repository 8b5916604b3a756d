#include "orbvo/orbslam2_keypoints.h"

#include "orbvo/feature_cache.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace maskfarm {

namespace {

// ORB-SLAM2's extractor settings in the kit's calib_to_yaml.py, and ORBextractor's constants.
constexpr int kLevels = 8;
constexpr float kScaleFactor = 1.2f;
constexpr int kIniThFast = 20, kMinThFast = 7;
constexpr int kEdgeThreshold = 19;
constexpr float kCellSize = 30;

// ORBextractor::ComputePyramid: each level resized from the one before, with a reflected border.
std::vector<cv::Mat> ComputePyramid(const cv::Mat& gray, std::vector<float>& scale) {
  std::vector<cv::Mat> pyramid(kLevels);
  scale.assign(kLevels, 1.0f);
  for (int level = 0; level < kLevels; ++level) {
    if (level > 0) scale[level] = scale[level - 1] * kScaleFactor;
    const cv::Size size(cvRound(gray.cols / scale[level]), cvRound(gray.rows / scale[level]));
    cv::Mat bordered(size.height + 2 * kEdgeThreshold, size.width + 2 * kEdgeThreshold, gray.type());
    pyramid[level] = bordered(cv::Rect(kEdgeThreshold, kEdgeThreshold, size.width, size.height));
    if (level == 0) {
      cv::copyMakeBorder(gray, bordered, kEdgeThreshold, kEdgeThreshold, kEdgeThreshold, kEdgeThreshold,
                         cv::BORDER_REFLECT_101);
    } else {
      cv::resize(pyramid[level - 1], pyramid[level], size, 0, 0, cv::INTER_LINEAR);
      cv::copyMakeBorder(pyramid[level], bordered, kEdgeThreshold, kEdgeThreshold, kEdgeThreshold, kEdgeThreshold,
                         cv::BORDER_REFLECT_101 + cv::BORDER_ISOLATED);
    }
  }
  return pyramid;
}

// ORBextractor::ComputeKeyPointsOctTree up to DistributeOctTree, for one level.
std::vector<cv::Point> LevelCorners(const cv::Mat& image, float scale) {
  const int min_x = kEdgeThreshold - 3, min_y = min_x;
  const int max_x = image.cols - kEdgeThreshold + 3, max_y = image.rows - kEdgeThreshold + 3;
  const float width = static_cast<float>(max_x - min_x), height = static_cast<float>(max_y - min_y);
  const int cols = static_cast<int>(width / kCellSize), rows = static_cast<int>(height / kCellSize);
  std::vector<cv::Point> corners;
  if (cols < 1 || rows < 1) return corners;  // a level smaller than a cell (ORB-SLAM2's loops run no cell)
  const int cell_w = static_cast<int>(std::ceil(width / cols)), cell_h = static_cast<int>(std::ceil(height / rows));
  std::vector<cv::KeyPoint> found;
  for (int i = 0; i < rows; ++i) {
    const int y0 = min_y + i * cell_h;
    if (y0 >= max_y - 3) continue;
    const int y1 = std::min(y0 + cell_h + 6, max_y);
    for (int j = 0; j < cols; ++j) {
      const int x0 = min_x + j * cell_w;
      if (x0 >= max_x - 6) continue;
      const int x1 = std::min(x0 + cell_w + 6, max_x);
      const cv::Mat cell = image.rowRange(y0, y1).colRange(x0, x1);
      cv::FAST(cell, found, kIniThFast, true);
      if (found.empty()) cv::FAST(cell, found, kMinThFast, true);
      for (const cv::KeyPoint& k : found) {
        // The masked variant's lookup: level pixels, border included, times the level's scale.
        corners.emplace_back(cvRound((k.pt.x + x0) * scale), cvRound((k.pt.y + y0) * scale));
      }
    }
  }
  return corners;
}

}  // namespace

std::vector<std::vector<cv::Point>> DetectOrbSlam2Corners(const cv::Mat& gray) {
  std::vector<float> scale;
  const std::vector<cv::Mat> pyramid = ComputePyramid(gray, scale);
  std::vector<std::vector<cv::Point>> corners(kLevels);
  for (int level = 0; level < kLevels; ++level) {
    corners[level] = LevelCorners(pyramid[level], scale[level]);
    for (cv::Point& p : corners[level]) {
      p.x = std::clamp(p.x, 0, gray.cols - 1);
      p.y = std::clamp(p.y, 0, gray.rows - 1);
    }
  }
  return corners;
}

std::vector<CornerCount> CountCorners(const std::vector<std::vector<uint32_t>>& classes) {
  std::vector<CornerCount> counts;
  for (size_t level = 0; level < classes.size(); ++level) {
    const size_t first = counts.size();
    for (const uint32_t covering : classes[level]) {
      size_t k = first;
      while (k < counts.size() && counts[k].classes != covering) ++k;
      if (k == counts.size()) counts.push_back({covering, static_cast<uint16_t>(level), 0});
      if (counts[k].count < UINT16_MAX) ++counts[k].count;
    }
  }
  return counts;
}

int OrbSlam2Keypoints(const FrameFeatures& frame, uint32_t applied, int features) {
  // ORBextractor's mnFeaturesPerLevel: a geometric share per level, the rest to the last.
  int budget[kLevels];
  const float factor = 1.0f / kScaleFactor;
  float share = features * (1 - factor) / (1 - std::pow(factor, static_cast<float>(kLevels)));
  int given = 0;
  for (int level = 0; level < kLevels - 1; ++level) {
    budget[level] = cvRound(share);
    given += budget[level];
    share *= factor;
  }
  budget[kLevels - 1] = std::max(features - given, 0);
  int unmasked[kLevels] = {};
  for (uint32_t k = 0; k < frame.corner_counts; ++k) {
    const CornerCount& c = frame.corners[k];
    if ((c.classes & applied) == 0 && c.level < kLevels) unmasked[c.level] += c.count;
  }
  int keypoints = 0;
  for (int level = 0; level < kLevels; ++level) keypoints += std::min(budget[level], unmasked[level]);
  return keypoints;
}

}  // namespace maskfarm
