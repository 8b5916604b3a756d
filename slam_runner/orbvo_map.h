#pragma once
// The embedded SLAM's map: a sliding window of keyframes, each owning the points it created.

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <deque>
#include <vector>

namespace maskfarm {

struct MapPoint {
  Eigen::Vector3d position;           // world
  std::array<uint8_t, 32> descriptor;  // from the keyframe that created it
  uint8_t octave = 0;
  int last_seen = 0;       // id of the newest keyframe that made or tracked it
  int tracked_frame = -1;  // the last frame it was an inlier of, or made on (the motion model's points)
  int matched_frame = -1;  // the frame whose first tracking stage matched it
};

// A keyframe's own observations, kept for monocular triangulation with later keyframes.
struct KeyframeFeature {
  Eigen::Vector2d pixel;
  std::array<uint8_t, 32> descriptor;
  uint8_t octave = 0;
  float depth = 0;      // metres, 0 without
  bool mapped = false;  // already observes a map point
};

struct Keyframe {
  int id = 0;  // keyframes made since the run started
  int frame = 0;
  Eigen::Isometry3d world_to_camera = Eigen::Isometry3d::Identity();
  std::vector<MapPoint> points;
  // Monocular: its selected features, for triangulation with later keyframes. RGB-D/stereo with
  // far_points: those it left unmapped that have depth, for later keyframes' far points.
  std::vector<KeyframeFeature> features;
  int observed = 0;  // map points it observes: those tracked when it was made, and its own
};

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

 private:
  int window_;
  int remember_ = 0;
  std::deque<Keyframe> keyframes_;
};

}  // namespace maskfarm
