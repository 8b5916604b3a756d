#include "orbvo/keyframe.h"

namespace maskfarm {

double Baseline(const Keyframe& keyframe, const Eigen::Isometry3d& world_to_camera) {
  return (keyframe.world_to_camera.inverse().translation() - world_to_camera.inverse().translation()).norm();
}

}  // namespace maskfarm
