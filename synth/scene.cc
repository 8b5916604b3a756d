#include "synth/scene.h"

#include <stdexcept>

namespace maskfarm::synth {

namespace {

bool PosesDiffer(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() > 1e-9 ||
         (a.linear() - b.linear()).norm() > 1e-9;
}

}  // namespace

bool Scene::ClassMoving(const std::string& cls, int frame) const {
  for (const SceneObject& object : objects) {
    if (object.class_name != cls) continue;
    const auto& pose = object.pose;
    if (frame > 0 && PosesDiffer(pose[frame], pose[frame - 1])) return true;
    if (frame + 1 < static_cast<int>(pose.size()) && PosesDiffer(pose[frame], pose[frame + 1])) {
      return true;
    }
  }
  return false;
}

}  // namespace maskfarm::synth
