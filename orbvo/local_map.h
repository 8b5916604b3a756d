#pragma once
// orbvo's map (ORB-SLAM2's Map with its local map, Tracking::UpdateLocalKeyFrames, and its
// keyframe culling, LocalMapping::KeyFrameCulling): a sliding window of keyframes, each owning the
// points it created. Departs: a keyframe leaves by age and disuse, not by redundancy (ORB-SLAM2
// culls a keyframe whose points 90 % of three others see), and the local map is the window itself,
// not the keyframes covisible with the frame.

#include "orbvo/keyframe.h"

#include <cstddef>
#include <cstdint>
#include <deque>

namespace maskfarm {

// The local map: the newest `window` keyframes, and with Remember() older ones whose points are
// still tracked. The others, and their points, are dropped, so a run's memory does not grow with
// the sequence length.
class LocalMap {
 public:
  explicit LocalMap(int window = 6) : window_(window) {}

  // remember > 0: a keyframe also stays while one of its points was made or tracked by one of the
  // newest `window` keyframes (ORB-SLAM2's local map of covisible keyframes), up to `remember`.
  void Remember(int keyframes) { remember_ = keyframes; }

  void Clear() { keyframes_.clear(); }
  bool Empty() const { return keyframes_.empty(); }
  void Add(Keyframe keyframe);
  const std::deque<Keyframe>& Keyframes() const { return keyframes_; }
  std::deque<Keyframe>& Keyframes() { return keyframes_; }
  const Keyframe& Newest() const { return keyframes_.back(); }
  size_t Points() const;
  // The keyframe that holds `point` and its index there; false for a point of no keyframe here.
  bool Locate(const MapPoint* point, int& maker, uint32_t& index) const;

 private:
  int window_;
  int remember_ = 0;
  std::deque<Keyframe> keyframes_;
};

}  // namespace maskfarm
