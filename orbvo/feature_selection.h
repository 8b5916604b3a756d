#pragma once

#include "orbvo/feature_cache.h"

#include <cstdint>
#include <vector>

namespace maskfarm {

// The features a run uses at one frame, none inside an applied class mask. From orbvo's pool: at
// most `budget`, spread over the grid as ORB-SLAM2 spreads its keypoints; cells emptied by the
// masks give their share to the others (water-filling: every cell gets the same quota, or all it
// has). From ORB-SLAM2's extractor: the keypoints it kept with the applied classes masked (the
// budget was the cache's). Appends pool indices to `selected` (cleared first).
void SelectFeatures(const FrameFeatures& frame, int cells, uint32_t applied_classes, int budget,
                    std::vector<uint32_t>& selected);

}  // namespace maskfarm
