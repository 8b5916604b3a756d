#include "orbvo/map_point.h"

#include "orbvo/feature_cache.h"
#include "orbvo/keyframe.h"

#include <cstring>

namespace maskfarm {

MapPoint NewMapPoint(const Keyframe& maker, const FrameFeatures& features, uint32_t i,
                     const Eigen::Vector3d& world) {
  MapPoint p;
  p.last_seen = maker.id;
  p.tracked_frame = maker.frame;
  p.position = world;
  std::memcpy(p.descriptor.data(), features.Descriptor(i), 32);
  p.octave = features.octave[i];
  p.SetAngle(features.angle[i]);
  return p;
}

}  // namespace maskfarm
