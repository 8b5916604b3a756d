#include "orbvo/stereo_matching.h"

#include "orbvo/frame_pool.h"
#include "orbvo/hamming.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace maskfarm {

namespace {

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

}  // namespace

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

}  // namespace maskfarm
