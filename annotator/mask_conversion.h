#pragma once
// The one place where the modules' mask types meet: the sampler's TemporalMask, the aggregator's
// MaskMatrix and the SLAM's per-frame MaskSchedule.

#include "aggregator/mask_matrix.h"
#include "sampler/temporal_mask.h"
#include "slam_runner/slam_backend.h"

namespace maskfarm {

MaskMatrix ToMaskMatrix(const TemporalMask& mask);
TemporalMask ToTemporalMask(const MaskMatrix& matrix);
MaskSchedule ToSchedule(const TemporalMask& mask);

}  // namespace maskfarm
