#pragma once
// One frame's feature pool as the cache builds it (ORB-SLAM2's Frame constructor with its
// ORBextractor, ComputeStereoFromRGBD and UndistortKeyPoints): ORB keypoints kept per grid cell,
// their descriptors, depth, the classes whose masks cover them; and ORB-SLAM2's own extractor's
// corners, counted by level and covering classes (orbslam2_keypoints.h), for where a map starts.
// Departs, with the pool extractor: a fixed pool per cell of OpenCV's ORB (Harris-ranked) where
// ORB-SLAM2 spreads its own FAST corners by an octree; with ORB-SLAM2's (orbslam2_extractor.h), its
// keypoints for every set of masked classes. Either way the selection of a run's features happens
// later (feature_selection.h). Internal to the cache.

#include "dataset/sequence.h"
#include "orbvo/feature_cache.h"
#include "orbvo/orbslam2_keypoints.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <cstdint>
#include <vector>

namespace maskfarm {

// One frame's pool while it is being built.
struct FramePool {
  std::vector<float> x, y, depth, angle;
  std::vector<uint32_t> classes;
  std::vector<uint16_t> cell;
  std::vector<uint8_t> octave;
  cv::Mat descriptors;
  std::vector<CornerCount> corners;
  std::vector<uint16_t> kept_in;  // ORB-SLAM2's extractor only
};

// ORB keypoints kept per grid cell (the strongest `pool_per_cell`), with descriptors; sorted by
// cell, then by decreasing response.
void DetectPool(const cv::Mat& gray, const FeatureCacheOptions& o, int cols, int rows,
                std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors);

// Frame f of the sequence: its pool on a grid of cols x rows cells. Throws std::runtime_error
// naming the file for a missing or corrupt image, depth or mask.
FramePool BuildPool(const Sequence& sequence, int f, const FeatureCacheOptions& o, int cols, int rows);

}  // namespace maskfarm
