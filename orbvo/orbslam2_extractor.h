#pragma once
// ORB-SLAM2's ORBextractor as the kit's masked variant runs it (ORBextractor::operator()): an image
// pyramid of 8 levels of scale 1.2, FAST corners per 30-pixel cell (threshold 20, or 7 in a cell
// where 20 finds none), the corners on masked pixels dropped, then per level DistributeOctTree
// keeps the level's share of the budget (up to 3 more, or all corners if fewer), spread over the
// level by a quadtree, and each kept corner gets its intensity-centroid orientation (IC_Angle).
// The feature cache runs it once per frame for every set of the classes that cover a corner there,
// so a run selects what ORB-SLAM2 would have extracted under its mask. Departs: descriptors are
// OpenCV's ORB on the same keypoints (the same test pattern, on OpenCV's pyramid); the centroid's
// disc is rounded row by row, without ORB-SLAM2's symmetry correction of its rows' widths.

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace maskfarm {

constexpr int kOrbSlam2Levels = 8;
constexpr float kOrbSlam2ScaleFactor = 1.2f;
// Sets of masked classes are enumerated per frame: 2^4 of them, one bit each of a keypoint's
// kept_in.
constexpr int kOrbSlam2MaxMaskedClasses = 4;

// ORBextractor's mnFeaturesPerLevel: a geometric share of `features` per level, the rest to the
// last.
int OrbSlam2LevelBudget(int level, int features);

// The pyramid (ORBextractor::ComputePyramid) and, per level, its FAST corners in level pixels with
// their FAST response (ComputeKeyPointsOctTree up to DistributeOctTree).
struct OrbSlam2Corners {
  std::vector<cv::Mat> pyramid;
  std::vector<float> scale;  // per level, level-0 pixels per level pixel
  std::vector<std::vector<cv::KeyPoint>> levels;
};
OrbSlam2Corners DetectOrbSlam2LevelCorners(const cv::Mat& gray);

// Per level, the classes covering each corner, looked up as the masked variant does: in the mask
// at the corner's level pixel times the level's scale. `class_masks[c]`: class c's mask as given
// (nonzero = masked; empty = none on this frame).
std::vector<std::vector<uint32_t>> ClassesOfCorners(const OrbSlam2Corners& corners,
                                                    const std::vector<cv::Mat>& class_masks);

// One frame extracted for every set of masked classes.
struct OrbSlam2Extraction {
  // Every keypoint kept under some set: level-0 pixels (ORB-SLAM2's mvKeys: level pixels times the
  // level's scale), octave, angle in degrees.
  std::vector<cv::KeyPoint> keypoints;
  // Bit s: kept when the classes of set s are masked, s numbering the subsets of `present` (bit k
  // of s: the k-th lowest class of present; MaskedSet gives s).
  std::vector<uint16_t> kept_in;
  uint32_t present = 0;  // the classes whose masks cover a corner of the frame
  // Per level, the classes covering each corner (for CountCorners).
  std::vector<std::vector<uint32_t>> corner_classes;
};

// `class_masks` as for ClassesOfCorners. Throws std::runtime_error naming `frame_name` when more
// than kOrbSlam2MaxMaskedClasses classes cover corners of the frame.
OrbSlam2Extraction ExtractOrbSlam2(const cv::Mat& gray, const std::vector<cv::Mat>& class_masks,
                                   int features, const std::string& frame_name);

// The index of the set `applied & present` among the subsets of `present` (OrbSlam2Extraction).
inline uint32_t MaskedSet(uint32_t applied, uint32_t present) {
  uint32_t set = 0;
  int k = 0;
  for (uint32_t bits = present; bits != 0; bits &= bits - 1, ++k) {
    if (applied & bits & (~bits + 1)) set |= 1u << k;
  }
  return set;
}

}  // namespace maskfarm
