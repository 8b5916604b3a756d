#pragma once

#include "orbvo/feature_cache.h"

#include <cstdint>
#include <vector>

namespace maskfarm {

// The features a run uses at one frame: at most `budget` from the pool, spread over the grid as
// ORB-SLAM2 spreads its keypoints, none inside an applied class mask. Cells emptied by the masks
// give their share to the others (water-filling: every cell gets the same quota, or all it has).
// Appends pool indices to `selected` (cleared first).
void SelectFeatures(const FrameFeatures& frame, int cells, uint32_t applied_classes, int budget,
                    std::vector<uint32_t>& selected);

}  // namespace maskfarm
