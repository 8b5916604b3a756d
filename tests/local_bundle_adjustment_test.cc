// ORB-SLAM2's local bundle adjustment as orbvo runs it (orbvo/local_bundle_adjustment.h): on a
// map made by hand, and in orbvo's runs.
#include "orbvo/local_bundle_adjustment.h"

#include "annotator/run_scoring.h"
#include "dataset/sequence_reader.h"
#include "orbvo/orbvo.h"
#include "test_data.h"

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

using namespace maskfarm;

namespace {

CameraModel Camera() {
  CameraModel camera;
  camera.pinhole.fx = camera.pinhole.fy = 525;
  camera.pinhole.cx = 319.5, camera.pinhole.cy = 239.5;
  camera.width = 640, camera.height = 480;
  camera.bf = 40;
  for (int level = 0; level < 16; ++level) {
    camera.scale2[level] = std::pow(1.44, level);
    camera.scale[level] = std::sqrt(camera.scale2[level]);
    camera.information[level] = 1 / camera.scale2[level];
    camera.sqrt_information[level] = std::sqrt(camera.information[level]);
  }
  return camera;
}

Eigen::Isometry3d Pose(double x, double yaw) {
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
  camera_to_world.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  camera_to_world.translation() = Eigen::Vector3d(x, 0, 0);
  return camera_to_world.inverse();
}

// What a keyframe at `world_to_camera` measures of `world` (with depth; a quarter-pixel noise);
// false outside the image.
bool Measure(const CameraModel& camera, const Eigen::Isometry3d& world_to_camera, int maker,
             uint32_t index, const Eigen::Vector3d& world, cv::RNG& rng, KeyframeObservation& o) {
  const Eigen::Vector3d p = world_to_camera * world;
  if (p.z() < 0.5) return false;
  const Eigen::Vector2d uv = camera.pinhole.Project(p);
  if (uv.x() < 0 || uv.y() < 0 || uv.x() >= camera.width || uv.y() >= camera.height) return false;
  o.maker = maker;
  o.index = index;
  o.pixel = uv + Eigen::Vector2d(rng.gaussian(0.25), rng.gaussian(0.25));
  o.right_u = o.pixel.x() - camera.bf / (p.z() * (1 + rng.gaussian(0.002)));
  o.octave = 0;
  return true;
}

double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse().translation() - b.inverse().translation()).norm();
}

}  // namespace

TEST_CASE(
    "local BA brings the newest keyframes and their points back to where they were seen from, and "
    "erases a wrong observation",
    "[orbvo][ba]") {
  // Five keyframes 10 cm apart, each making 60 points 1.2-2.5 m away; the first one's points and
  // its pose are true (it holds the gauge). The others start 2-3 cm and 0.3 degrees off, their
  // points where those poses put them; one observation is 25 pixels off (a wrong match).
  const CameraModel camera = Camera();
  cv::RNG rng(11);
  std::vector<Eigen::Isometry3d> truth;
  LocalMap map(10);
  std::vector<Keyframe> keyframes(5);
  std::vector<std::vector<Eigen::Vector3d>> true_points(5);
  for (int k = 0; k < 5; ++k) {
    truth.push_back(Pose(0.1 * k, 0.02 * k));
    keyframes[k].id = k;
    keyframes[k].frame = 10 * k;
    keyframes[k].world_to_camera = truth[k];
    if (k > 0) {
      Eigen::Isometry3d off = Eigen::Isometry3d::Identity();
      off.linear() = Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized())
                         .toRotationMatrix();
      off.translation() = Eigen::Vector3d(0.015 * k / 2.0 + 0.01, -0.01, 0.02);
      keyframes[k].world_to_camera = off * truth[k];
    }
    for (int i = 0; i < 60; ++i) {
      const Eigen::Vector3d in_camera(rng.uniform(-0.8, 0.8), rng.uniform(-0.6, 0.6),
                                      rng.uniform(1.2, 2.5));
      true_points[k].push_back(truth[k].inverse() * in_camera);
      MapPoint point{};
      point.position =
          keyframes[k].world_to_camera.inverse() * in_camera;  // as the wrong pose saw it
      keyframes[k].points.push_back(point);
    }
  }
  // Every keyframe observes every point it can see, measured from where it truly is.
  for (int k = 0; k < 5; ++k) {
    for (int maker = 0; maker < 5; ++maker) {
      for (uint32_t i = 0; i < true_points[maker].size(); ++i) {
        KeyframeObservation o;
        if (Measure(camera, truth[k], maker, i, true_points[maker][i], rng, o))
          keyframes[k].observations.push_back(o);
      }
    }
  }
  keyframes[3].observations[7].pixel += Eigen::Vector2d(25, -25);
  const Eigen::Vector2d wrong_pixel = keyframes[3].observations[7].pixel;
  double before = 0;  // the later keyframes' points: the first one's are true
  for (int k = 1; k < 5; ++k) {
    for (size_t i = 0; i < true_points[k].size(); ++i)
      before += (keyframes[k].points[i].position - true_points[k][i]).norm();
  }
  for (Keyframe& k : keyframes) map.Add(std::move(k));

  const LocalBundleAdjustmentSummary summary =
      LocalBundleAdjustment(map, camera, LocalBundleAdjustmentOptions{});
  INFO("chi2 " << summary.initial_chi2 << " -> " << summary.final_chi2 << ", "
               << summary.observations << " observations, " << summary.erased << " erased");
  REQUIRE(summary.keyframes == 4);
  REQUIRE(summary.points > 250);  // those of the first keyframe the others see, and all of theirs
  for (int k = 0; k < 5; ++k) {
    INFO("keyframe " << k);
    REQUIRE(TranslationError(map.Keyframes()[k].world_to_camera, truth[k]) < 0.002);
  }
  double after = 0;
  for (int k = 1; k < 5; ++k) {
    for (size_t i = 0; i < true_points[k].size(); ++i) {
      after += (map.Keyframes()[k].points[i].position - true_points[k][i]).norm();
    }
  }
  INFO("mean point error " << before / 240 << " m before, " << after / 240 << " after");
  REQUIRE(after < before / 4);
  // The wrong observation is gone, and few of the true ones (95 % gates) with it.
  const auto& left = map.Keyframes()[3].observations;
  REQUIRE(std::none_of(left.begin(), left.end(),
                       [&](const KeyframeObservation& o) { return o.pixel == wrong_pixel; }));
  REQUIRE(summary.erased >= 1);
  REQUIRE(summary.erased <= summary.observations / 20);
}

TEST_CASE("orbvo with local BA tracks a static scene, every frame, ATE well under 1 cm",
          "[orbvo][ba]") {
  // On by default for RGB-D (2026-12-22), behind its own switch for stereo, never for monocular.
  const OrbvoOptions defaults;
  REQUIRE(defaults.LocalBundleAdjustment(SensorMode::kRgbd));
  REQUIRE_FALSE(defaults.LocalBundleAdjustment(SensorMode::kStereo));
  REQUIRE_FALSE(defaults.LocalBundleAdjustment(SensorMode::kMono));
  const Sequence sequence = ReadSequence(SyntheticSequence("static", "rgbd"));
  FeatureCacheOptions cache_options;
  cache_options.mode = sequence.default_mode;
  const FeatureCache cache = FeatureCache::Build(sequence, cache_options);
  const TemporalMask none(sequence.Frames(), sequence.Classes(), 0);
  const RunResult run = RunOrbvo(cache, sequence.calibration, none, 1, defaults);
  const RunScore score = ScoreRun(sequence, ReadGroundTruth(sequence), run, ScoringOptions{});
  INFO("ATE " << (score.ate_rmse ? *score.ate_rmse : -1));
  REQUIRE(score.tracked == 300);
  REQUIRE(*score.ate_rmse < 0.007);
  // The default adjusts: without BA the same run reports other poses.
  OrbvoOptions without = defaults;
  without.local_bundle_adjustment = false;
  const RunResult unadjusted = RunOrbvo(cache, sequence.calibration, none, 1, without);
  REQUIRE(unadjusted.TrackedFrames() == 300);
  double largest_difference = 0;
  for (size_t i = 0; i < run.frames.size(); ++i) {
    const Eigen::Vector3d d = run.frames[i].camera_to_world.translation() -
                              unadjusted.frames[i].camera_to_world.translation();
    largest_difference = std::max(largest_difference, d.norm());
  }
  INFO("largest position difference " << largest_difference);
  REQUIRE(largest_difference > 1e-6);
}
