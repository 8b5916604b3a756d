#pragma once
// orbvo's settings (what ORB-SLAM2 reads from its settings file, and the switches between ORB-SLAM2's
// behaviour and orbvo's earlier one, each measured in docs/orbvo.md).

#include "core/sensor_mode.h"
#include "orbvo/pnp_ransac.h"

#include <string>

namespace maskfarm {

// orbvo's results version: raised whenever the same options give other runs (a default or the
// code changed). The orbvo backend's config hash carries it (annotator/farm_config.cc), so that a
// database is never resumed across such a change. 2 (2026-12-21): the defaults since 2026-12-17,
// min_init_keypoints 500 among them, had changed runs without it. 3 (2026-12-22): local bundle
// adjustment on for RGB-D.
constexpr int kOrbvoResultsVersion = 3;

struct OrbvoOptions {
  int features = 1000;                // per frame, spread over the grid (ORB-SLAM2 uses 1000-3000)
  int min_tracking_inliers = 30;      // fewer: the frame is lost
  int min_map_features = 80;          // features with depth needed to start a map
  // A map starts (RGB-D/stereo) on a frame with more than min_init_keypoints keypoints as
  // ORB-SLAM2's extractor would give it with its masks (orbslam2_keypoints.h): ORB-SLAM2's own
  // rule, N > 500. With 0, on one with min_init_features selected features instead, orbvo's rule
  // before 2026-12-21: its pool does not thin under a mask as ORB-SLAM2's keypoints do, and no
  // one count of it stands for their 500 (docs/orbvo.md, "Where the runs part, counted"). Stereo
  // keeps that rule: the kit's stereo takes blur-filled views, which the count does not model.
  int min_init_keypoints = 500;
  int min_init_keypoints_stereo = 0;
  int min_init_features = 200;
  int local_keyframes = 6;
  // A keyframe older than the newest local_keyframes stays in the local map while one of those
  // tracked one of its points, up to this many keyframes in all (ORB-SLAM2's local map of
  // covisible keyframes: points made on an object while it stood still stay). 0: the newest only.
  int remember_keyframes = 30;
  // Monocular keyframes: when fewer of the newest keyframe's points match, or every so many frames.
  // RGB-D/stereo keyframes follow ORB-SLAM2's rule (docs/orbvo.md).
  double keyframe_match_ratio = 0.7;
  int max_frames_between_keyframes = 15;
  // RGB-D keyframes: the points the frame's inliers are compared with are ORB-SLAM2's
  // nRefMatches, the reference keyframe's points seen by enough keyframes (once the map has more
  // than 2, those it tracked, not those it made). false: every point of the newest keyframe
  // (orbvo before 2026-12-19; docs/orbvo.md).
  bool ref_min_observations = true;
  // The same for stereo, off: ORB-SLAM2's stereo references rank masks further from orbvo with it
  // (validation seed 304: median rho 0.831 -> 0.798, regret 0 -> 0.159; docs/orbslam2.md).
  bool ref_min_observations_stereo = false;
  // ORB-SLAM2's tracking in two stages: a first pose from the last frame's points projected with
  // the motion prediction (TrackWithMotionModel) or, failing that, from the newest keyframe's points
  // matched by descriptor (TrackReferenceKeyFrame); only from that pose the local map. false: the
  // local map straight from the prediction (orbvo before 2026-12-15; docs/orbvo.md).
  bool two_stage_tracking = true;
  // The first stage's pose (motion model, reference keyframe) only places the local-map search's
  // windows (10 px and more) and starts the final refinement, which stops at pnp.refine_tolerance:
  // its own refinement stops at updates under this (metres and radians: a millimetre, a quarter
  // pixel at 2 m).
  double first_stage_tolerance = 1e-3;
  // TrackWithMotionModel's window at level 0, in pixels, twice it when too few points match.
  // ORB-SLAM2's th is 15 for RGB-D and monocular, 7 for stereo; orbvo's stereo keeps 15: with 7 the
  // stereo references rank masks the same within the noise between orbvo's seeds, and its best
  // mask on validation's inversion-304 costs ORB-SLAM2 0.159 (docs/orbvo.md, "Stereo's window").
  double motion_model_window = 15.0;
  double motion_model_window_stereo = 15.0;
  // ORB-SLAM2's rotation-consistency check (ORBmatcher's checkOrientation) in the first stage's
  // searches and relocalisation: only the matches whose rotation between the point's last view and
  // the feature falls in the three fullest 30-degree bins are kept. Off: on our ORB-SLAM2
  // references it moved which sequences agree, not how many (validation median rho 0.826 -> 0.793;
  // docs/orbvo.md, "The rotation check").
  bool orientation_check = false;
  // The local-map search: window in pixels at level 0, Hamming bound (of 256 bits; ORB-SLAM2's
  // TH_HIGH) and best / second-best ratio (ORB-SLAM2's 0.8), the ratio applied only against a
  // runner-up on the same pyramid level, as ORB-SLAM2's (false: against any runner-up).
  double match_radius = 10.0;
  int max_descriptor_distance = 100;
  double match_ratio = 0.8;
  bool ratio_same_level = true;
  // What a run does once tracking is lost (docs/orbvo.md, "Tracking loss").
  //   kRelocalize, as ORB-SLAM2: the frames stay lost (untracked, not in the trajectory) until one
  //   relocalises against the map. A map that is still young (reset_max_keyframes keyframes or
  //   fewer made since it started) is reset instead: it is dropped, and with it the frames tracked
  //   so far, as ORB-SLAM2's Reset() drops them from the trajectory; the next frame starts anew.
  //   kReinit (orbvo before 2026-12): after frames_before_new_map lost frames with enough features,
  //   a new map from the last known pose, every later frame tracked.
  enum class LostRule { kRelocalize, kReinit };
  LostRule lost = LostRule::kRelocalize;
  int reset_max_keyframes = 5;        // ORB-SLAM2: a map of <= 5 keyframes is reset when lost
  // kRelocalize: a reset whose new map starts more than this many frames later ends the run with
  // no trajectory at all, as the kit's ORB-SLAM2 examples do: they crash after such a reset (an
  // ORB-SLAM2 bug the server adapter works around; docs/orbvo.md, "Tracking loss"). 4 models
  // those examples (../shared/refdata/orbslam2_scores); -1, the default, ORB-SLAM2 without the
  // crash: a reset never ends the run.
  int reset_restart_frames = -1;
  // > 0: RGB-D/stereo keyframes make points only of features closer than this many baselines, or
  // of the 100 closest, and a keyframe is also made when few close points are tracked (ORB-SLAM2's
  // ThDepth, 40 in its TUM settings). 0: points of every feature with depth.
  double th_depth = 40;
  // With th_depth: the 100 closest count the features the keyframe already tracks, as
  // CreateNewKeyFrame's nPoints does, so a keyframe that tracks 100 near points makes only those
  // nearer than ThDepth. false: 100 new points at least (orbvo before 2026-12-21).
  bool close_points_count_tracked = false;
  // With th_depth: a keyframe also maps a far feature that a local keyframe at least a baseline
  // away saw too (ORB-SLAM2's local mapping, CreateNewMapPoints, for RGB-D and stereo).
  bool far_points = true;
  // RGB-D: ORB-SLAM2's local bundle adjustment after each keyframe (local_bundle_adjustment.h),
  // over the observations keyframes then keep, and each frame's pose reported relative to the
  // newest keyframe when it was tracked, as ORB-SLAM2 saves its trajectory. On since 2026-12-22:
  // the kept-aside median 0.766 -> 0.798, the validation half's the same, 8 % of a tracked run's
  // speed. Stereo has its own switch, off: there it ranks further from ORB-SLAM2 on both halves
  // (docs/orbvo.md, "ORB-SLAM2's local bundle adjustment"). Monocular has none.
  bool local_bundle_adjustment = true;
  bool local_bundle_adjustment_stereo = false;
  int frames_before_new_map = 3;      // kReinit: lost frames with enough features before a new map
  // Monocular initialisation: the two views need this median parallax and this many inliers.
  double mono_init_parallax_px = 12.0;
  int mono_init_min_points = 60;
  PnpOptions pnp;

  void Check() const;  // throws std::invalid_argument
  // Whether a run of this sensor adjusts its local map: local_bundle_adjustment for RGB-D, its
  // stereo switch for stereo, never for monocular.
  bool LocalBundleAdjustment(SensorMode mode) const;
};

// "relocalize" / "reinit"; throws std::invalid_argument naming the value.
OrbvoOptions::LostRule ParseLostRule(const std::string& name);
std::string LostRuleName(OrbvoOptions::LostRule rule);

}  // namespace maskfarm
