#include "orbvo/orbslam2_keypoints.h"

#include "orbvo/feature_cache.h"
#include "orbvo/orbslam2_extractor.h"

#include <algorithm>
#include <cmath>

namespace maskfarm {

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
  int unmasked[kOrbSlam2Levels] = {};
  for (uint32_t k = 0; k < frame.corner_counts; ++k) {
    const CornerCount& c = frame.corners[k];
    if ((c.classes & applied) == 0 && c.level < kOrbSlam2Levels) unmasked[c.level] += c.count;
  }
  int keypoints = 0;
  for (int level = 0; level < kOrbSlam2Levels; ++level) {
    keypoints += std::min(OrbSlam2LevelBudget(level, features), unmasked[level]);
  }
  return keypoints;
}

}  // namespace maskfarm
