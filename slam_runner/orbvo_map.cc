#include "slam_runner/orbvo_map.h"

namespace maskfarm {

void LocalMap::Add(Keyframe keyframe) {
  keyframes_.push_back(std::move(keyframe));
  while (static_cast<int>(keyframes_.size()) > window_) keyframes_.pop_front();
}

size_t LocalMap::Points() const {
  size_t n = 0;
  for (const auto& k : keyframes_) n += k.points.size();
  return n;
}

}  // namespace maskfarm
