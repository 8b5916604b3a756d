#include "orbvo/keyframe.h"

#include "orbvo/feature_cache.h"

namespace maskfarm {

double Baseline(const Keyframe& keyframe, const Eigen::Isometry3d& world_to_camera) {
  return (keyframe.world_to_camera.inverse().translation() - world_to_camera.inverse().translation()).norm();
}

KeyframeObservation Observe(int maker, size_t index, const Eigen::Vector2d& pixel, double depth,
                            uint8_t octave, double bf) {
  KeyframeObservation o;
  o.maker = maker;
  o.index = static_cast<uint32_t>(index);
  o.pixel = pixel;
  o.right_u = depth > 0 ? pixel.x() - bf / depth : -1.0;
  o.octave = octave;
  return o;
}

KeyframeObservation ObserveFeature(int maker, size_t index, const FrameFeatures& features,
                                   uint32_t i, double bf) {
  return Observe(maker, index, {features.x[i], features.y[i]}, features.depth[i], features.octave[i],
                 bf);
}

size_t AddOwnPoint(Keyframe& keyframe, const FrameFeatures& features, uint32_t i,
                   const Eigen::Vector3d& world, bool observe, double bf) {
  keyframe.points.push_back(NewMapPoint(keyframe, features, i, world));
  const size_t index = keyframe.points.size() - 1;
  if (observe) keyframe.observations.push_back(ObserveFeature(keyframe.id, index, features, i, bf));
  return index;
}

}  // namespace maskfarm
