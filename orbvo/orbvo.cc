#include "orbvo/orbvo.h"

#include "orbvo/tracking.h"

#include <stdexcept>
#include <string>

namespace maskfarm {

void CheckMaskFrames(const TemporalMask& mask, const FeatureCache& cache) {
  if (mask.frames != cache.Frames()) {
    throw std::invalid_argument("the temporal mask has " + std::to_string(mask.frames) + " frames, the sequence " +
                                std::to_string(cache.Frames()));
  }
}

RunResult RunOrbvo(const FeatureCache& cache, const Calibration& calibration, const TemporalMask& mask,
                   uint64_t seed, const OrbvoOptions& options, TrackingTrace* trace) {
  options.Check();
  CheckMaskFrames(mask, cache);
  const CameraModel camera = CameraModel::Of(calibration, cache, options.th_depth);
  Tracking tracking(cache, camera, seed, options);
  tracking.Trace(trace);
  return tracking.Run(mask);
}

}  // namespace maskfarm
