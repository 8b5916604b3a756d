#pragma once
// A point of orbvo's map (ORB-SLAM2's MapPoint): where it is, the descriptor and pyramid level of
// the feature that made it, and the stamps that tracking and the local map read. Departs: one
// descriptor, the maker's, where ORB-SLAM2 keeps the most distinctive of all its observations
// (measured: no gain, docs/orbvo.md); no observation list, normal or scale range.

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdint>

namespace maskfarm {

struct FrameFeatures;
struct Keyframe;

struct MapPoint {
  Eigen::Vector3d position;           // world
  std::array<uint8_t, 32> descriptor;  // from the keyframe that created it
  uint8_t octave = 0;
  // Orientation of the feature it was last an inlier of, or was made from, in hundredths of a
  // degree (two bytes, so that a point stays 72 bytes, the size the searches stream through): the
  // rotation histogram compares it with a candidate's (ORB-SLAM2 takes the last frame's or the
  // reference keyframe's keypoint).
  uint16_t angle_hundredths = 0;
  int last_seen = 0;       // id of the newest keyframe that made or tracked it
  int tracked_frame = -1;  // the last frame it was an inlier of, or made on (the motion model's points)
  int matched_frame = -1;  // the frame whose first tracking stage matched it

  void SetAngle(float degrees) { angle_hundredths = static_cast<uint16_t>(std::lround(degrees * 100.0f) % 36000); }
  float AngleDegrees() const { return angle_hundredths / 100.0f; }
};

// The point that feature `i` of the frame `maker` is made of puts at `world`.
MapPoint NewMapPoint(const Keyframe& maker, const FrameFeatures& features, uint32_t i,
                     const Eigen::Vector3d& world);

}  // namespace maskfarm
