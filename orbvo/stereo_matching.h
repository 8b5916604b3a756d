#pragma once
// Depth from a rectified stereo pair (ORB-SLAM2's Frame::ComputeStereoMatches): each left keypoint
// matched along its row against the right image's pool, then refined to a sub-pixel disparity by
// SAD over a window and a parabola. Departs: candidates are the right pool's keypoints within the
// pyramid's band of rows, matched by Hamming distance with a ratio test (ORB-SLAM2 takes the best
// under its mean threshold and rejects by the SAD's spread). Internal to the cache.

#include "dataset/sequence.h"
#include "orbvo/feature_cache.h"

#include <opencv2/core.hpp>

#include <vector>

namespace maskfarm {

// Depth in metres (0: none) of each left keypoint; the right pool is detected on the same grid.
std::vector<float> StereoDepth(const std::vector<cv::KeyPoint>& left, const cv::Mat& left_desc,
                               const cv::Mat& left_gray, const cv::Mat& right_gray,
                               const Sequence& sequence, const FeatureCacheOptions& o, int cols,
                               int rows);

}  // namespace maskfarm
