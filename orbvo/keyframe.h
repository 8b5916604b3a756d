#pragma once
// A keyframe of orbvo's map (ORB-SLAM2's KeyFrame): its pose, the points it made and, for later
// point creation, the features it left unmapped. Departs: a keyframe owns its points (ORB-SLAM2's
// map owns them and keyframes observe them), so a keyframe dropped from the window takes its
// points along; no covisibility graph, no bag of words.

#include "orbvo/map_point.h"

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace maskfarm {

// A keyframe's own observations, kept for monocular triangulation with later keyframes.
struct KeyframeFeature {
  Eigen::Vector2d pixel;
  std::array<uint8_t, 32> descriptor;
  uint8_t octave = 0;
  float depth = 0;      // metres, 0 without
  bool mapped = false;  // already observes a map point
};

// What a keyframe measured of a map point (ORB-SLAM2's KeyFrame::mvpMapPoints with the keypoint,
// for its local bundle adjustment). The point is named by its maker keyframe's id and its index
// there, not by address: a copy of the map (a shared prefix's checkpoint) refers to its own points.
struct KeyframeObservation {
  int maker = 0;
  uint32_t index = 0;
  Eigen::Vector2d pixel;
  double right_u = -1;  // u - bf / depth (ORB-SLAM2's mvuRight); < 0 without depth
  uint8_t octave = 0;
};

struct Keyframe {
  int id = 0;  // keyframes made since the run started
  int frame = 0;
  Eigen::Isometry3d world_to_camera = Eigen::Isometry3d::Identity();
  std::vector<MapPoint> points;
  // Monocular: its selected features, for triangulation with later keyframes. RGB-D/stereo with
  // far_points: those it left unmapped that have depth, for later keyframes' far points.
  std::vector<KeyframeFeature> features;
  // Map points it tracked when it was made (0 for a map's first keyframe); it observes those and
  // its own.
  int tracked = 0;
  // With local_bundle_adjustment: its observations of those points and of its own.
  std::vector<KeyframeObservation> observations;
};

// A measurement (pixel, depth or 0 for none, level) as an observation of point `index` of keyframe
// `maker`; ObserveFeature takes it from feature i of `features`.
KeyframeObservation Observe(int maker, size_t index, const Eigen::Vector2d& pixel, double depth,
                            uint8_t octave, double bf);
KeyframeObservation ObserveFeature(int maker, size_t index, const FrameFeatures& features,
                                   uint32_t i, double bf);
// Adds the point `keyframe` makes of its feature i at `world` and, with `observe` (local bundle
// adjustment), its observation of it; returns the point's index.
size_t AddOwnPoint(Keyframe& keyframe, const FrameFeatures& features, uint32_t i,
                   const Eigen::Vector3d& world, bool observe, double bf);

// Distance between a keyframe's camera centre and that of the pose `world_to_camera`, in map
// units (monocular maps start with a median depth of 1, so this is also a parallax measure).
double Baseline(const Keyframe& keyframe, const Eigen::Isometry3d& world_to_camera);

}  // namespace maskfarm
