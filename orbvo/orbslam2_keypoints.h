#pragma once
// How many keypoints ORB-SLAM2's extractor would give a frame with some classes masked
// (ORBextractor::operator() as the kit's masked variant runs it, counted, not extracted:
// orbslam2_extractor.h extracts): its FAST corners per pyramid level (8 levels of scale 1.2,
// 30-pixel cells with threshold 20, 7 in a cell where 20 finds none), those on masked pixels
// dropped, then DistributeOctTree keeping at most the level's share of the budget (fewer when the
// corners are fewer). The cache records the corners per level and per set of
// classes covering them; a frame's count is then a sum, for any mask. ORB-SLAM2 starts a map on a
// frame with more than 500 (StereoInitialization), and orbvo's pool, 12 per cell, does not thin
// under a mask as ORB-SLAM2's keypoints do (docs/orbvo.md, "Where the runs part, counted").

#include <cstdint>
#include <vector>

namespace maskfarm {

struct FrameFeatures;

// Corners on one pyramid level covered by exactly the classes `classes`.
struct CornerCount {
  uint32_t classes = 0;
  uint16_t level = 0;
  uint16_t count = 0;
};
static_assert(sizeof(CornerCount) == 8, "CornerCount is part of the feature cache's file format");

// Corners counted by level and covering classes, from the classes covering each corner of each
// level.
std::vector<CornerCount> CountCorners(const std::vector<std::vector<uint32_t>>& classes);

// ORB-SLAM2's keypoints (Frame::N) with `applied` classes masked and a budget of `features`.
int OrbSlam2Keypoints(const FrameFeatures& frame, uint32_t applied, int features);

}  // namespace maskfarm
