#include "orbvo/orbvo.h"

#include "orbvo/tracking.h"

#include <stdexcept>
#include <string>

namespace maskfarm {

RunResult RunOrbvo(const FeatureCache& cache, const Calibration& calibration, const TemporalMask& mask,
                   uint64_t seed, const OrbvoOptions& options) {
  options.Check();
  if (mask.frames != cache.Frames()) {
    throw std::invalid_argument("the temporal mask has " + std::to_string(mask.frames) +
                                " frames, the sequence " + std::to_string(cache.Frames()));
  }
  const CameraModel camera = CameraModel::Of(calibration, cache, options.th_depth);
  return Tracking(cache, camera, seed, options).Run(mask);
}

}  // namespace maskfarm
