#pragma once
// orbvo: the embedded SLAM, a reading of ORB-SLAM2 for the farm's runs. ORB features from the
// shared feature cache, a local map of keyframes, projection matching, P3P-RANSAC and motion-only
// refinement; RGB-D, stereo and monocular. It behaves like ORB-SLAM2 where the annotation depends
// on it: it follows the majority of the features (so a dominant moving object drags it), it loses
// tracking when too few features are left, and its RANSAC draws come from the run's seed.
//
// Its parts, each beside the ORB-SLAM2 file it mirrors (docs/orbvo.md has the table):
//   tracking.h        Tracking.cc (Track, TrackWithMotionModel, TrackReferenceKeyFrame,
//                     TrackLocalMap, Relocalization, Reset)
//   local_mapping.h   LocalMapping.cc, Tracking::NeedNewKeyFrame, Tracking::CreateNewKeyFrame
//   initialization.h  Tracking::StereoInitialization, MonocularInitialization, Initializer.cc
//   triangulation.h   Initializer::Triangulate
//   orb_matcher.h     ORBmatcher.cc        hamming.h     ORBmatcher::DescriptorDistance
//   local_map.h       Map.cc               keyframe.h    KeyFrame.cc     map_point.h  MapPoint.cc
//   frame.h           Frame.cc             camera.h      Frame's camera statics
//   pose_estimation.h PnPsolver.cc, Optimizer::PoseOptimization (pnp_ransac.h: the solvers;
//                     pose_optimization.h: ORB-SLAM2's own, an option)
//   feature_cache.h   ORBextractor.cc, Frame::ComputeStereoMatches (frame_pool.h, stereo_matching.h)
//   feature_selection.h  ORBextractor::DistributeOctTree, for orbvo's pool
//   orbslam2_extractor.h ORBextractor.cc itself, the cache's other front end (orbslam2_keypoints.h:
//                     its count)
//   options.h         the settings file

#include "core/run_result.h"
#include "core/temporal_mask.h"
#include "orbvo/feature_cache.h"
#include "orbvo/options.h"
#include "orbvo/tracking_trace.h"

#include <cstdint>

namespace maskfarm {

struct Calibration;

// Throws std::invalid_argument when `mask` has another number of frames than the cache.
void CheckMaskFrames(const TemporalMask& mask, const FeatureCache& cache);

// Runs orbvo over a feature cache: frame f with the classes mask.At(f, c) masked; with `trace`,
// also what tracking decided on at each frame processed. Throws std::invalid_argument for options
// that fail Check() or a mask of another length.
RunResult RunOrbvo(const FeatureCache& cache, const Calibration& calibration, const TemporalMask& mask,
                   uint64_t seed, const OrbvoOptions& options, TrackingTrace* trace = nullptr);

}  // namespace maskfarm
