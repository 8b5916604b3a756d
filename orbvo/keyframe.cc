#include "orbvo/keyframe.h"

#include "orbvo/feature_cache.h"

namespace maskfarm {

double Baseline(const Keyframe& keyframe, const Eigen::Isometry3d& world_to_camera) {
  return (keyframe.world_to_camera.inverse().translation() - world_to_camera.inverse().translation()).norm();
}

KeyframeObservation ObserveFeature(int maker, size_t index, const FrameFeatures& features,
                                   uint32_t i, double bf) {
  KeyframeObservation o;
  o.maker = maker;
  o.index = static_cast<uint32_t>(index);
  o.pixel = {features.x[i], features.y[i]};
  o.right_u = features.depth[i] > 0 ? features.x[i] - bf / features.depth[i] : -1.0;
  o.octave = features.octave[i];
  return o;
}

}  // namespace maskfarm
