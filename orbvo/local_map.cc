#include "orbvo/local_map.h"

#include <algorithm>

namespace maskfarm {

void LocalMap::Add(Keyframe keyframe) {
  keyframes_.push_back(std::move(keyframe));
  if (remember_ <= 0) {
    while (static_cast<int>(keyframes_.size()) > window_) keyframes_.pop_front();
    return;
  }
  const int recent = keyframes_.back().id - window_ + 1;
  for (auto it = keyframes_.begin(); it != keyframes_.end() && it->id < recent;) {
    const bool seen = std::any_of(it->points.begin(), it->points.end(),
                                  [&](const MapPoint& p) { return p.last_seen >= recent; });
    it = seen ? std::next(it) : keyframes_.erase(it);
  }
  while (static_cast<int>(keyframes_.size()) > std::max(window_, remember_)) keyframes_.pop_front();
}

size_t LocalMap::Points() const {
  size_t n = 0;
  for (const auto& k : keyframes_) n += k.points.size();
  return n;
}

bool LocalMap::Locate(const MapPoint* point, int& maker, uint32_t& index) const {
  for (const Keyframe& k : keyframes_) {
    const MapPoint* first = k.points.data();
    if (k.points.empty() || point < first || point >= first + k.points.size()) continue;
    maker = k.id;
    index = static_cast<uint32_t>(point - k.points.data());
    return true;
  }
  return false;
}

}  // namespace maskfarm
