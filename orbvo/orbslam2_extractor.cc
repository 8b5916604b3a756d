#include "orbvo/orbslam2_extractor.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <stdexcept>

namespace maskfarm {

namespace {

// ORBextractor's constants, and the kit's settings (calib_to_yaml.py).
constexpr int kIniThFast = 20, kMinThFast = 7;
constexpr int kEdgeThreshold = 19;
constexpr float kCellSize = 30;
constexpr int kHalfPatch = 15;

// ORBextractor::ComputePyramid: each level resized from the one before, with a reflected border.
std::vector<cv::Mat> ComputePyramid(const cv::Mat& gray, std::vector<float>& scale) {
  std::vector<cv::Mat> pyramid(kOrbSlam2Levels);
  scale.assign(kOrbSlam2Levels, 1.0f);
  for (int level = 0; level < kOrbSlam2Levels; ++level) {
    if (level > 0) scale[level] = scale[level - 1] * kOrbSlam2ScaleFactor;
    const cv::Size size(cvRound(gray.cols / scale[level]), cvRound(gray.rows / scale[level]));
    cv::Mat bordered(size.height + 2 * kEdgeThreshold, size.width + 2 * kEdgeThreshold,
                     gray.type());
    pyramid[level] = bordered(cv::Rect(kEdgeThreshold, kEdgeThreshold, size.width, size.height));
    if (level == 0) {
      cv::copyMakeBorder(gray, bordered, kEdgeThreshold, kEdgeThreshold, kEdgeThreshold,
                         kEdgeThreshold, cv::BORDER_REFLECT_101);
    } else {
      cv::resize(pyramid[level - 1], pyramid[level], size, 0, 0, cv::INTER_LINEAR);
      cv::copyMakeBorder(pyramid[level], bordered, kEdgeThreshold, kEdgeThreshold, kEdgeThreshold,
                         kEdgeThreshold, cv::BORDER_REFLECT_101 + cv::BORDER_ISOLATED);
    }
  }
  return pyramid;
}

// The rectangle of a level FAST searches (minBorderX .. maxBorderX and the same in y).
cv::Rect2f SearchedArea(const cv::Mat& level) {
  const float min = kEdgeThreshold - 3;
  return {min, min, static_cast<float>(level.cols - kEdgeThreshold + 3) - min,
          static_cast<float>(level.rows - kEdgeThreshold + 3) - min};
}

// ComputeKeyPointsOctTree's FAST pass over one level, cell by cell.
std::vector<cv::KeyPoint> LevelCorners(const cv::Mat& image) {
  const cv::Rect2f area = SearchedArea(image);
  const int min_x = static_cast<int>(area.x), min_y = static_cast<int>(area.y);
  const int max_x = static_cast<int>(area.x + area.width),
            max_y = static_cast<int>(area.y + area.height);
  const int cols = static_cast<int>(area.width / kCellSize),
            rows = static_cast<int>(area.height / kCellSize);
  std::vector<cv::KeyPoint> corners;
  // A level smaller than a cell has none: ORB-SLAM2's loops run no cell there.
  if (cols < 1 || rows < 1) return corners;
  const int cell_w = static_cast<int>(std::ceil(area.width / cols));
  const int cell_h = static_cast<int>(std::ceil(area.height / rows));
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
      for (cv::KeyPoint k : found) {
        k.pt += cv::Point2f(static_cast<float>(x0), static_cast<float>(y0));
        corners.push_back(k);
      }
    }
  }
  return corners;
}

// A node of DistributeOctTree: a rectangle of the level and the corners in it.
struct OctNode {
  float x0, y0, x1, y1;
  std::vector<int> corners;
};

// ExtractorNode::DivideNode: the four quarters that hold corners.
void DivideNode(const OctNode& node, const std::vector<cv::KeyPoint>& corners,
                std::vector<OctNode>& out) {
  const float half_x = std::ceil((node.x1 - node.x0) / 2),
              half_y = std::ceil((node.y1 - node.y0) / 2);
  const float mid_x = node.x0 + half_x, mid_y = node.y0 + half_y;
  OctNode quarters[4] = {{node.x0, node.y0, mid_x, mid_y, {}},
                         {mid_x, node.y0, node.x1, mid_y, {}},
                         {node.x0, mid_y, mid_x, node.y1, {}},
                         {mid_x, mid_y, node.x1, node.y1, {}}};
  for (int k : node.corners) {
    const cv::Point2f& p = corners[static_cast<size_t>(k)].pt;
    quarters[(p.x < mid_x ? 0 : 1) + (p.y < mid_y ? 0 : 2)].corners.push_back(k);
  }
  for (OctNode& q : quarters) {
    if (!q.corners.empty()) out.push_back(std::move(q));
  }
}

// ORBextractor::DistributeOctTree over the corners `candidates` of a level: the searched area cut
// into squares, then nodes split into quarters, every node while that stays short of `target`,
// then the fullest first until there are `target` nodes or none can split; the strongest corner
// of each node is kept.
std::vector<int> DistributeOctTree(const std::vector<cv::KeyPoint>& corners,
                                   const std::vector<int>& candidates, const cv::Rect2f& area,
                                   int target) {
  if (candidates.empty() || target <= 0) return {};
  const int initial = std::max(1, static_cast<int>(std::lround(area.width / area.height)));
  const float step = area.width / static_cast<float>(initial);
  std::vector<OctNode> nodes(static_cast<size_t>(initial));
  for (int i = 0; i < initial; ++i) {
    nodes[static_cast<size_t>(i)] = {
        area.x + step * i, area.y, area.x + step * (i + 1), area.y + area.height, {}};
  }
  for (int k : candidates) {
    const float x = corners[static_cast<size_t>(k)].pt.x - area.x;
    nodes[static_cast<size_t>(std::clamp(static_cast<int>(x / step), 0, initial - 1))]
        .corners.push_back(k);
  }
  nodes.erase(std::remove_if(nodes.begin(), nodes.end(),
                             [](const OctNode& n) { return n.corners.empty(); }),
              nodes.end());
  while (static_cast<int>(nodes.size()) < target) {
    const auto splittable = static_cast<int>(std::count_if(
        nodes.begin(), nodes.end(), [](const OctNode& n) { return n.corners.size() > 1; }));
    if (splittable == 0) break;
    std::vector<OctNode> next;
    if (static_cast<int>(nodes.size()) + 3 * splittable <= target) {
      for (const OctNode& n : nodes) {
        if (n.corners.size() > 1) {
          DivideNode(n, corners, next);
        } else {
          next.push_back(n);
        }
      }
    } else {
      std::stable_sort(nodes.begin(), nodes.end(), [](const OctNode& a, const OctNode& b) {
        return a.corners.size() > b.corners.size();
      });
      size_t count = nodes.size(), i = 0;
      for (; i < nodes.size() && static_cast<int>(count) < target && nodes[i].corners.size() > 1;
           ++i) {
        const size_t before = next.size();
        DivideNode(nodes[i], corners, next);
        count += next.size() - before - 1;
      }
      for (; i < nodes.size(); ++i) next.push_back(std::move(nodes[i]));
    }
    const bool grew = next.size() != nodes.size();
    nodes = std::move(next);
    if (!grew) break;  // only coincident corners left to split
  }
  std::vector<int> kept;
  for (const OctNode& n : nodes) {
    kept.push_back(*std::max_element(n.corners.begin(), n.corners.end(), [&](int a, int b) {
      return corners[static_cast<size_t>(a)].response < corners[static_cast<size_t>(b)].response;
    }));
  }
  return kept;
}

// ORBextractor's IC_Angle: the direction from the corner to the intensity centroid of the disc
// of radius 15 around it, in degrees.
float IntensityCentroidAngle(const cv::Mat& image, cv::Point2f pt) {
  static const std::vector<int> half_width = [] {
    std::vector<int> w(kHalfPatch + 1);
    for (int v = 0; v <= kHalfPatch; ++v) {
      w[static_cast<size_t>(v)] =
          cvRound(std::sqrt(static_cast<double>(kHalfPatch * kHalfPatch - v * v)));
    }
    return w;
  }();
  const int cx = cvRound(pt.x), cy = cvRound(pt.y);
  double m01 = 0, m10 = 0;
  for (int v = -kHalfPatch; v <= kHalfPatch; ++v) {
    // The level's view has a 19-pixel border around it, so the disc stays in memory.
    const uint8_t* row = image.ptr<uint8_t>(cy + v);
    const int w = half_width[static_cast<size_t>(std::abs(v))];
    for (int u = -w; u <= w; ++u) {
      m10 += u * row[cx + u];
      m01 += v * row[cx + u];
    }
  }
  return cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
}

}  // namespace

int OrbSlam2LevelBudget(int level, int features) {
  const float factor = 1.0f / kOrbSlam2ScaleFactor;
  float share =
      features * (1 - factor) / (1 - std::pow(factor, static_cast<float>(kOrbSlam2Levels)));
  int given = 0;
  for (int l = 0; l < kOrbSlam2Levels - 1; ++l) {
    const int budget = cvRound(share);
    if (l == level) return budget;
    given += budget;
    share *= factor;
  }
  return std::max(features - given, 0);
}

OrbSlam2Corners DetectOrbSlam2LevelCorners(const cv::Mat& gray) {
  OrbSlam2Corners corners;
  corners.pyramid = ComputePyramid(gray, corners.scale);
  for (const cv::Mat& level : corners.pyramid) corners.levels.push_back(LevelCorners(level));
  return corners;
}

std::vector<std::vector<uint32_t>> ClassesOfCorners(const OrbSlam2Corners& corners,
                                                    const std::vector<cv::Mat>& class_masks) {
  const cv::Size image = corners.pyramid.front().size();
  std::vector<std::vector<uint32_t>> classes(corners.levels.size());
  for (size_t level = 0; level < corners.levels.size(); ++level) {
    const float scale = corners.scale[level];
    for (const cv::KeyPoint& k : corners.levels[level]) {
      const cv::Point at(std::clamp(cvRound(k.pt.x * scale), 0, image.width - 1),
                         std::clamp(cvRound(k.pt.y * scale), 0, image.height - 1));
      uint32_t covering = 0;
      for (size_t c = 0; c < class_masks.size(); ++c) {
        if (!class_masks[c].empty() && class_masks[c].at<uint8_t>(at)) covering |= 1u << c;
      }
      classes[level].push_back(covering);
    }
  }
  return classes;
}

OrbSlam2Extraction ExtractOrbSlam2(const cv::Mat& gray, const std::vector<cv::Mat>& class_masks,
                                   int features, const std::string& frame_name) {
  const OrbSlam2Corners corners = DetectOrbSlam2LevelCorners(gray);
  OrbSlam2Extraction out;
  out.corner_classes = ClassesOfCorners(corners, class_masks);
  for (const std::vector<uint32_t>& level : out.corner_classes) {
    for (const uint32_t classes : level) out.present |= classes;
  }
  const auto present = static_cast<int>(std::bitset<32>(out.present).count());
  if (present > kOrbSlam2MaxMaskedClasses) {
    throw std::runtime_error(frame_name + ": " + std::to_string(present) +
                             " classes cover corners, more than the " +
                             std::to_string(kOrbSlam2MaxMaskedClasses) +
                             " ORB-SLAM2's extractor is run for (use the pool extractor)");
  }
  for (int level = 0; level < kOrbSlam2Levels; ++level) {
    const std::vector<cv::KeyPoint>& level_corners = corners.levels[static_cast<size_t>(level)];
    const std::vector<uint32_t>& classes = out.corner_classes[static_cast<size_t>(level)];
    const cv::Mat& image = corners.pyramid[static_cast<size_t>(level)];
    std::vector<uint32_t> covering;  // per corner, the set of its classes
    for (const uint32_t c : classes) covering.push_back(MaskedSet(c, out.present));
    std::vector<uint16_t> kept_in(level_corners.size(), 0);
    std::vector<int> candidates;
    for (uint32_t set = 0; set < (1u << present); ++set) {
      candidates.clear();
      for (size_t k = 0; k < level_corners.size(); ++k) {
        if ((covering[k] & set) == 0) candidates.push_back(static_cast<int>(k));
      }
      for (int k : DistributeOctTree(level_corners, candidates, SearchedArea(image),
                                     OrbSlam2LevelBudget(level, features))) {
        kept_in[static_cast<size_t>(k)] |= static_cast<uint16_t>(1u << set);
      }
    }
    const float scale = corners.scale[static_cast<size_t>(level)];
    for (size_t k = 0; k < level_corners.size(); ++k) {
      if (!kept_in[k]) continue;
      cv::KeyPoint key = level_corners[k];
      key.angle = IntensityCentroidAngle(image, key.pt);
      key.octave = level;
      key.size = 31 * scale;
      key.pt *= scale;
      out.keypoints.push_back(key);
      out.kept_in.push_back(kept_in[k]);
    }
  }
  return out;
}

}  // namespace maskfarm
