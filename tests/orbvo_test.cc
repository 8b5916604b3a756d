#include "dataset/sequence_reader.h"
#include "orbvo/feature_selection.h"
#include "orbvo/orb_matcher.h"
#include "orbvo/orbslam2_extractor.h"
#include "orbvo/orbslam2_keypoints.h"
#include "orbvo/orbvo.h"
#include "orbvo/pose_optimization.h"
#include "orbvo/shared_prefixes.h"
#include "annotator/run_scoring.h"
#include "test_data.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

using namespace maskfarm;

namespace {

struct Fixture {
  Sequence sequence;
  FeatureCache cache;
  Trajectory groundtruth;

  Fixture(const std::string& scenario, const std::string& mode) : Fixture(SyntheticSequence(scenario, mode)) {}

  explicit Fixture(const std::string& dir) : sequence(ReadSequence(dir)) {
    FeatureCacheOptions options;
    options.mode = sequence.default_mode;
    cache = FeatureCache::Build(sequence, options);
    groundtruth = ReadGroundTruth(sequence);
  }

  RunScore Score(const TemporalMask& mask, uint64_t seed = 1, const OrbvoOptions& options = {}) const {
    const RunResult run = RunOrbvo(cache, sequence.calibration, mask, seed, options);
    ScoringOptions scoring;
    scoring.alignment = cache.Mode() == SensorMode::kMono ? AlignmentKind::kSim3 : AlignmentKind::kSe3;
    return ScoreRun(sequence, groundtruth, run, scoring);
  }

  TemporalMask Oracle() const { return ReadOracle(sequence); }
  // One class, as runs of equal bits: "0x40 1x50 0x30" (proxy_fidelity prints masks so).
  TemporalMask FromRuns(const std::string& runs) const {
    TemporalMask mask(sequence.Frames(), 1);
    int frame = 0;
    std::istringstream in(runs);
    for (std::string run; in >> run;) {
      for (int n = std::stoi(run.substr(2)); n > 0; --n) mask.Set(frame++, 0, run[0] == '1');
    }
    REQUIRE(frame == sequence.Frames());
    return mask;
  }
  TemporalMask None() const { return TemporalMask(sequence.Frames(), sequence.Classes(), 0); }
  TemporalMask All() const { return TemporalMask(sequence.Frames(), sequence.Classes(), 1); }
};

std::string Describe(const RunScore& s) {
  return "USM " + std::to_string(s.Value()) + " TR " + std::to_string(s.tracking_rate) + " ATE " +
         (s.ate_rmse ? std::to_string(*s.ate_rmse) : std::string("-"));
}

}  // namespace

TEST_CASE("orbvo RGB-D and stereo track a static scene, every frame, ATE well under 1 cm", "[orbvo]") {
  for (const std::string mode : {"rgbd", "stereo"}) {
    const Fixture f("static", mode);
    const RunScore score = f.Score(f.None());
    INFO(mode << ": " << Describe(score));
    REQUIRE(score.tracked == 300);
    REQUIRE(*score.ate_rmse < 0.007);
  }
}

TEST_CASE("orbvo monocular tracks after its two-view initialisation, Sim(3) ATE under 2 cm", "[orbvo]") {
  const Fixture f("static", "mono");
  const RunScore score = f.Score(f.None());
  INFO(Describe(score));
  REQUIRE(score.tracking_rate > 0.8);
  REQUIRE(*score.ate_rmse < 0.02);
}

TEST_CASE("inversion: always masking beats never masking", "[orbvo][scenario]") {
  const Fixture f("inversion", "rgbd");
  const RunScore never = f.Score(f.None()), always = f.Score(f.All());
  INFO("never " << Describe(never) << " / always " << Describe(always));
  REQUIRE(always.Value() > never.Value() + 0.3);
  REQUIRE(*never.ate_rmse > 0.1);  // it followed the object
}

TEST_CASE("static-dominant: never masking beats always masking", "[orbvo][scenario]") {
  const Fixture f("static-dominant", "rgbd");
  const RunScore never = f.Score(f.None()), always = f.Score(f.All());
  INFO("never " << Describe(never) << " / always " << Describe(always));
  REQUIRE(never.Value() > always.Value() + 0.3);
  REQUIRE(always.tracking_rate < 0.9);  // masking left too few features
}

// On the late-mover sequence real ORB-SLAM2 ran (../shared/refdata/orbslam2_scores: never 0.336,
// always 0.784, oracle 0.514 with 54 % of the frames tracked), masking only while the object moves
// is worse than masking always: the room behind the object is beyond ThDepth, barely in the map,
// and once the object is masked the run is lost for good. Until 2026-12 orbvo scored that oracle
// 0.94. (On the 300-frame render of seed 1 orbvo now tracks the oracle through; on seeds 2-4 it
// loses it as here: docs/dataset.md.)
TEST_CASE("late-mover, as ORB-SLAM2 ran it: always masking beats switching, the far room is not in the map", "[orbvo][scenario]") {
  const Fixture f(OrbSlam2ScoredSequence("late-mover", 102));
  const RunScore never = f.Score(f.None()), always = f.Score(f.All()), oracle = f.Score(f.Oracle());
  INFO("never " << Describe(never) << " / always " << Describe(always) << " / oracle " << Describe(oracle));
  REQUIRE(always.Value() > oracle.Value() + 0.05);
  REQUIRE(always.Value() > never.Value() + 0.3);
  REQUIRE(oracle.tracking_rate < 0.7);  // lost once the object is masked, never relocalised
  REQUIRE(*oracle.ate_rmse < 0.01);     // what it tracked, it tracked well
}

TEST_CASE("late-mover-near: masking only while the object moves beats both, for a SLAM that maps close points", "[orbvo][scenario]") {
  const Fixture f("late-mover-near", "rgbd");
  const RunScore never = f.Score(f.None()), always = f.Score(f.All()), oracle = f.Score(f.Oracle());
  INFO("never " << Describe(never) << " / always " << Describe(always) << " / oracle " << Describe(oracle));
  REQUIRE(oracle.Value() > never.Value() + 0.05);
  REQUIRE(oracle.Value() > always.Value() + 0.05);
  REQUIRE(always.tracking_rate < 0.8);  // masked from the start, no map can start for a while
  REQUIRE(oracle.tracking_rate > 0.95);  // the wall mapped while the object stood still carries it
}

// On the inversion sequence real ORB-SLAM2 ran, it tracks every frame of every mask. Of two masks
// that switch four times (its samples s8 and s13), orbvo tracks both to the end too, and on the
// first only with the far points its local mapping makes between keyframes a baseline apart (the
// room behind the object is beyond ThDepth). Until 2026-12-19 it also needed its memory (an older
// keyframe kept in the local map while the frame shares points with it) on both masks, and each of
// the two was needed on the second: with ORB-SLAM2's nRefMatches it makes fewer keyframes, so the
// six newest span more of the sequence (docs/orbvo.md, "Keyframes").
TEST_CASE("orbvo tracks the far room through four switches as ORB-SLAM2 does, with its far points", "[orbvo]") {
  const Fixture f(OrbSlam2ScoredSequence("inversion", 101));
  OrbvoOptions memory_only;
  memory_only.far_points = false;
  for (const std::string runs : {"0x20 1x42 0x34 1x24", "1x22 0x22 1x25 0x27 1x24"}) {
    const TemporalMask mask = f.FromRuns(runs);
    const auto tracked = [&](const OrbvoOptions& options) {
      return RunOrbvo(f.cache, f.sequence.calibration, mask, 1, options).TrackedFrames();
    };
    const int both = tracked(OrbvoOptions{}), remembers = tracked(memory_only);
    INFO(runs << ": tracked " << both << ", without far points " << remembers);
    REQUIRE(both == f.sequence.Frames());
    if (runs == "0x20 1x42 0x34 1x24") REQUIRE(remembers < 0.92 * f.sequence.Frames());
  }
}

TEST_CASE("two-class: masking the moving person, not the parked car, beats both", "[orbvo][scenario]") {
  const Fixture f("two-class", "rgbd");
  const RunScore never = f.Score(f.None()), always = f.Score(f.All()), oracle = f.Score(f.Oracle());
  INFO("never " << Describe(never) << " / always " << Describe(always) << " / oracle " << Describe(oracle));
  REQUIRE(oracle.Value() > never.Value() + 0.05);
  REQUIRE(oracle.Value() > always.Value() + 0.05);
  REQUIRE(always.tracking_rate < 0.5);  // the car carries the tracking
}

TEST_CASE("orbvo is deterministic per seed, and the seed changes its RANSAC draws", "[orbvo]") {
  const Fixture f("inversion", "rgbd");
  const TemporalMask mask = f.Oracle();
  auto run = [&](uint64_t seed) { return RunOrbvo(f.cache, f.sequence.calibration, mask, seed, OrbvoOptions{}); };
  const RunResult a = run(7), b = run(7), c = run(8);
  bool identical = true, differs = false;
  for (size_t i = 0; i < a.frames.size(); ++i) {
    identical = identical && a.frames[i].tracked == b.frames[i].tracked &&
                a.frames[i].camera_to_world.matrix() == b.frames[i].camera_to_world.matrix();
    differs = differs || a.frames[i].camera_to_world.matrix() != c.frames[i].camera_to_world.matrix();
  }
  REQUIRE(identical);
  REQUIRE(differs);
  // ... and the spread between seeds is small next to what masking changes.
  const RunScore sa = f.Score(mask, 7), sc = f.Score(mask, 8);
  REQUIRE(std::abs(*sa.ate_rmse - *sc.ate_rmse) < 0.01);
}

TEST_CASE("a saved feature cache maps back and gives the identical run", "[orbvo]") {
  const Fixture f("late-mover", "rgbd");
  const std::string path = (std::filesystem::temp_directory_path() / "maskfarm_cache_test.bin").string();
  f.cache.Save(path);
  const FeatureCache loaded = FeatureCache::Load(path);
  REQUIRE(loaded.Frames() == f.cache.Frames());
  REQUIRE(loaded.Bytes() == f.cache.Bytes());
  const RunResult a = RunOrbvo(f.cache, f.sequence.calibration, f.Oracle(), 3, OrbvoOptions{});
  const RunResult b = RunOrbvo(loaded, f.sequence.calibration, f.Oracle(), 3, OrbvoOptions{});
  for (size_t i = 0; i < a.frames.size(); ++i) {
    REQUIRE(a.frames[i].camera_to_world.matrix() == b.frames[i].camera_to_world.matrix());
  }
  std::FILE* truncated = std::fopen(path.c_str(), "r+");
  REQUIRE(truncated);
  std::fclose(truncated);
  std::filesystem::resize_file(path, 100);
  REQUIRE_THROWS_WITH(FeatureCache::Load(path), Catch::Contains("truncated"));
}

TEST_CASE("RGB-D depth is read at the keypoint, the depth-edge rule is an option and part of the cache's key", "[orbvo]") {
  const Fixture f("inversion", "rgbd");
  FeatureCacheOptions edges;
  edges.skip_depth_edges = true;
  REQUIRE(edges.Key() != FeatureCacheOptions{}.Key());
  const FeatureCache skipping = FeatureCache::Build(f.sequence, edges);
  auto with_depth = [](const FrameFeatures& frame) {
    int n = 0;
    for (uint32_t i = 0; i < frame.count; ++i) n += frame.depth[i] > 0;
    return n;
  };
  const FrameFeatures &all = f.cache.Frame(0), &skipped = skipping.Frame(0);
  REQUIRE(all.count == skipped.count);
  REQUIRE(with_depth(all) == static_cast<int>(all.count));  // the room is within max_depth
  REQUIRE(with_depth(skipped) < 0.9 * with_depth(all));     // the silhouette's corners lose it
}

TEST_CASE("feature selection spreads the budget and never takes a masked feature", "[orbvo]") {
  const Fixture f("inversion", "rgbd");
  std::vector<uint32_t> selected;
  for (int frame : {0, 150}) {
    const FrameFeatures& pool = f.cache.Frame(frame);
    SelectFeatures(pool, f.cache.Cells(), 0u, 1000, selected);
    REQUIRE(selected.size() == 1000);
    size_t on_object = 0;
    for (uint32_t i : selected) on_object += pool.classes[i] & 1u;
    SelectFeatures(pool, f.cache.Cells(), 1u, 1000, selected);
    for (uint32_t i : selected) REQUIRE((pool.classes[i] & 1u) == 0);
    // The masked object's share went to the rest of the image.
    size_t unmasked = 0;
    for (uint32_t i = 0; i < pool.count; ++i) unmasked += (pool.classes[i] & 1u) == 0;
    REQUIRE(selected.size() == std::min<size_t>(1000, unmasked));
    REQUIRE(on_object > 300);  // the object dominates the unmasked selection
  }
}

TEST_CASE("ORB-SLAM2's rotation check keeps the matches of the three fullest 30-degree bins", "[orbvo]") {
  // Rotation = the point's angle minus its feature's: 40 matches near 3 degrees (bin 0), 10 near
  // -2 (358, ORB-SLAM2's bin 12), 3 near 90 (bin 3, under a tenth of bin 0's 40).
  std::vector<float> feature_angle;
  std::vector<MapPoint> points;
  const auto add = [&](int n, float point_angle, float angle) {
    for (int k = 0; k < n; ++k) {
      points.emplace_back();
      points.back().SetAngle(point_angle);
      feature_angle.push_back(angle);
    }
  };
  add(40, 13.0f, 10.0f);
  add(10, 1.0f, 3.0f);
  add(3, 100.0f, 10.0f);
  FrameFeatures frame;
  frame.count = static_cast<uint32_t>(feature_angle.size());
  frame.angle = feature_angle.data();
  std::vector<Match> matches;
  Match before{nullptr, 0, false};  // matches before `from` are another search's: left alone
  matches.push_back(before);
  for (uint32_t i = 0; i < frame.count; ++i) matches.push_back({&points[i], i, false});
  KeepConsistentRotations(frame, matches, 1);
  REQUIRE(matches.size() == 1 + 50);
  REQUIRE(matches[0].point == nullptr);
  for (size_t k = 1; k < matches.size(); ++k) REQUIRE(matches[k].feature < 50);
  // With 50 near 90 degrees the third bin holds more than a tenth of the first: all kept.
  add(47, 100.0f, 10.0f);
  frame.count = static_cast<uint32_t>(feature_angle.size());
  frame.angle = feature_angle.data();
  matches.clear();
  for (uint32_t i = 0; i < frame.count; ++i) matches.push_back({&points[i], i, false});
  KeepConsistentRotations(frame, matches, 0);
  REQUIRE(matches.size() == frame.count);
}

TEST_CASE("the cache keeps each feature's ORB orientation, and orbvo tracks with the rotation check on", "[orbvo]") {
  const Fixture f("static", "rgbd");
  const FrameFeatures& pool = f.cache.Frame(0);
  std::set<int> degrees;
  for (uint32_t i = 0; i < pool.count; ++i) {
    REQUIRE(pool.angle[i] >= 0.0f);
    REQUIRE(pool.angle[i] < 360.0f);
    degrees.insert(static_cast<int>(pool.angle[i]));
  }
  REQUIRE(degrees.size() > 180);  // orientations of real corners, not a constant
  OrbvoOptions options;
  options.orientation_check = true;
  const RunScore score = f.Score(f.None(), 1, options);
  INFO(Describe(score));
  REQUIRE(score.tracked == 300);
  REQUIRE(*score.ate_rmse < 0.007);
}

TEST_CASE("ORB-SLAM2's PoseOptimization finds the pose from a start centimetres off and drops gross outliers", "[orbvo]") {
  // 200 points 1.5-4 m in front of the camera, half of them with a measured depth; every fifth
  // observation moved 15-40 pixels (a wrong match). The start is 4 cm and 1.5 degrees off.
  PinholeIntrinsics camera;
  camera.fx = camera.fy = 520, camera.cx = 320, camera.cy = 240;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.3, -0.1, 0.5);
  PnpCorrespondences data;
  data.bf = camera.fx * 0.08;
  cv::RNG rng(7);
  std::vector<uint8_t> outlier;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d in_camera(rng.uniform(-1.0, 1.0), rng.uniform(-0.8, 0.8), rng.uniform(1.5, 4.0));
    data.world.push_back(truth.inverse() * in_camera);
    Eigen::Vector2d pixel = camera.Project(in_camera) + Eigen::Vector2d(rng.gaussian(0.3), rng.gaussian(0.3));
    outlier.push_back(i % 5 == 0);
    if (outlier.back()) pixel += Eigen::Vector2d(rng.uniform(15.0, 40.0), rng.uniform(-40.0, -15.0));
    data.pixel.push_back(pixel);
    data.disparity.push_back(i % 2 ? data.bf / in_camera.z() + rng.gaussian(0.3) : -1.0);
    data.scale2.push_back(1.0);
    data.information.push_back(1.0);
    data.sqrt_information.push_back(1.0);
  }
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.linear() = Eigen::AngleAxisd(1.5 * M_PI / 180, Eigen::Vector3d(0, 1, 0)).toRotationMatrix();
  start.translation() = Eigen::Vector3d(0.03, 0.02, -0.0173);
  PnpResult result;
  result.world_to_camera = start * truth;
  OptimizePose(data, camera, PnpOptions{}, result);
  const Eigen::Isometry3d error = result.world_to_camera * truth.inverse();
  INFO("translation error " << error.translation().norm() << " m, inliers " << result.inliers);
  REQUIRE(error.translation().norm() < 0.002);
  REQUIRE(Eigen::AngleAxisd(error.linear()).angle() < 0.1 * M_PI / 180);
  int kept_outliers = 0, dropped_inliers = 0;
  for (size_t i = 0; i < outlier.size(); ++i) {
    kept_outliers += outlier[i] && result.inlier[i];
    dropped_inliers += !outlier[i] && !result.inlier[i];
  }
  REQUIRE(kept_outliers == 0);
  REQUIRE(dropped_inliers <= 8);  // 95 % gates: some true observations fall outside
  REQUIRE(result.inliers == static_cast<int>(std::count(result.inlier.begin(), result.inlier.end(), 1)));
}

TEST_CASE("orbvo tracks with ORB-SLAM2's PoseOptimization in place of its own refinement", "[orbvo]") {
  const Fixture f("static", "rgbd");
  OrbvoOptions options;
  options.pnp.orbslam2_pose_optimization = true;
  const RunScore score = f.Score(f.None(), 1, options);
  INFO(Describe(score));
  REQUIRE(score.tracked == 300);
  REQUIRE(*score.ate_rmse < 0.007);
}

TEST_CASE("ORB-SLAM2's keypoints counted as its masked extractor keeps them, and a map starts where they pass 500", "[orbvo]") {
  // The count: per level the smaller of the level's share of the budget and its unmasked corners.
  FrameFeatures frame;
  const std::vector<CornerCount> counts = CountCorners({{0u, 1u, 1u, 0u}, {}, {1u}, {}, {}, {}, {}, {0u}});
  REQUIRE(counts.size() == 4);  // level 0: uncovered 2, class 0 covers 2; level 2: 1; level 7: 1
  REQUIRE(counts[0].level == 0);
  REQUIRE(counts[0].classes == 0u);
  REQUIRE(counts[0].count == 2);
  REQUIRE(counts[1].count == 2);
  frame.corner_counts = static_cast<uint32_t>(counts.size());
  frame.corners = counts.data();
  REQUIRE(OrbSlam2Keypoints(frame, 0u, 1000) == 6);
  REQUIRE(OrbSlam2Keypoints(frame, 1u, 1000) == 3);
  REQUIRE(OrbSlam2Keypoints(frame, 2u, 1000) == 6);  // a class covering nothing takes nothing
  // ORBextractor's shares of 1,000 over 8 levels: 217 at level 0, 60 at level 7.
  const std::vector<CornerCount> many = CountCorners({std::vector<uint32_t>(300, 0u), {}, {}, {}, {}, {}, {},
                                                      std::vector<uint32_t>(100, 0u)});
  frame.corner_counts = static_cast<uint32_t>(many.size());
  frame.corners = many.data();
  REQUIRE(OrbSlam2Keypoints(frame, 0u, 1000) == 217 + 60);
  // A flat image has no corner on any level; a rendered frame has some on every one.
  const std::vector<std::vector<cv::KeyPoint>> flat =
      DetectOrbSlam2LevelCorners(cv::Mat(480, 640, CV_8U, cv::Scalar(128))).levels;
  REQUIRE(flat.size() == 8);
  for (const auto& level : flat) REQUIRE(level.empty());
  // A small noisy image has corners on its fine levels; its coarsest levels are smaller than a
  // cell and have none (ORB-SLAM2's loop over cells runs no cell there).
  cv::Mat noise(120, 160, CV_8U);
  cv::randu(noise, 0, 255);
  const std::vector<std::vector<cv::KeyPoint>> small = DetectOrbSlam2LevelCorners(noise).levels;
  REQUIRE_FALSE(small[0].empty());
  REQUIRE(small[7].empty());

  // late-mover starts masked behind a close object: the map starts on the first frame whose
  // counted keypoints with the object masked pass 500 (ORB-SLAM2's rule), later than on the 200
  // selected features of orbvo's earlier rule, which start it where ORB-SLAM2 does not.
  const Fixture f("late-mover", "rgbd");
  const TemporalMask all = f.All();
  int first_over = -1;
  for (int frame_id = 0; frame_id < f.sequence.Frames() && first_over < 0; ++frame_id) {
    if (OrbSlam2Keypoints(f.cache.Frame(frame_id), all.ClassBits(frame_id), 1000) > 500) first_over = frame_id;
  }
  TrackingTrace trace;
  RunOrbvo(f.cache, f.sequence.calibration, all, 1, OrbvoOptions{}, &trace);
  const auto started = std::find_if(trace.begin(), trace.end(), [](const TrackingTraceFrame& t) { return t.state == 2; });
  REQUIRE(started != trace.end());
  INFO("first frame over 500 keypoints " << first_over << ", map started at " << started->frame);
  REQUIRE(first_over > 0);
  REQUIRE(started->frame >= first_over);
  REQUIRE(started->frame <= first_over + 2);  // and 80 of the selected features with depth
  OrbvoOptions earlier;
  earlier.min_init_keypoints = 0;
  TrackingTrace before;
  RunOrbvo(f.cache, f.sequence.calibration, all, 1, earlier, &before);
  const auto started_before = std::find_if(before.begin(), before.end(), [](const TrackingTraceFrame& t) { return t.state == 2; });
  REQUIRE(started_before != before.end());
  REQUIRE(started_before->frame < started->frame);
}

TEST_CASE("a temporal mask of the wrong length is refused", "[orbvo]") {
  const Fixture f("static", "rgbd");
  REQUIRE_THROWS_WITH(RunOrbvo(f.cache, f.sequence.calibration, TemporalMask(10, 1), 1, OrbvoOptions{}),
                      Catch::Contains("10 frames, the sequence 300"));
}

namespace {

// static-dominant with the object masked on frames [first, last): too few features are left to
// track on, and the unmasked object is the same scene as before.
TemporalMask MaskedBetween(const Fixture& f, int first, int last) {
  TemporalMask mask = f.None();
  for (int frame = first; frame < last; ++frame) mask.Set(frame, 0, 1);
  return mask;
}

int TrackedIn(const RunResult& run, int first, int last) {
  int n = 0;
  for (int frame = first; frame < last; ++frame) n += run.frames[static_cast<size_t>(frame)].tracked;
  return n;
}

}  // namespace

TEST_CASE("tracking loss as ORB-SLAM2: lost until relocalised, a young map reset (nothing left if it restarts late as the kit's examples), reinit kept", "[orbvo]") {
  const Fixture f("static-dominant", "rgbd");
  OrbvoOptions relocalize, reinit, mature;
  reinit.lost = OrbvoOptions::LostRule::kReinit;
  // Lost once the mask leaves too few features, with a mature map. The camera of static-dominant
  // is slow, and with ORB-SLAM2's keyframe rule 30 frames make fewer than 6 keyframes: the map is
  // declared mature here by taking the young-map reset away.
  mature.reset_max_keyframes = 0;
  const TemporalMask late = MaskedBetween(f, 30, 150);
  const RunResult a = RunOrbvo(f.cache, f.sequence.calibration, late, 1, mature);
  const RunResult b = RunOrbvo(f.cache, f.sequence.calibration, late, 1, reinit);
  INFO("relocalize: " << a.TrackedFrames() << " tracked, " << a.map_resets << " resets; reinit: "
                      << b.TrackedFrames() << " tracked, " << b.map_resets << " resets");
  REQUIRE(a.map_resets == 0);
  REQUIRE(TrackedIn(a, 0, 30) == 30);
  REQUIRE(TrackedIn(a, 60, 150) == 0);    // lost while masked: no pose, no new map
  REQUIRE(TrackedIn(a, 160, 300) == 140);  // relocalised on the old map once the mask is off
  REQUIRE(b.map_resets >= 1);              // the earlier rule starts a new map instead ...
  REQUIRE(TrackedIn(b, 60, 150) > 0);      // ... and reports the masked frames as tracked
  // Lost with a map of one keyframe: ORB-SLAM2 resets, and the frames tracked on it are dropped;
  // by default (ORB-SLAM2 without its crash after a reset) the run goes on however late the new
  // map starts.
  REQUIRE(relocalize.reset_restart_frames == -1);
  const TemporalMask long_gap = MaskedBetween(f, 3, 120);
  const RunResult young = RunOrbvo(f.cache, f.sequence.calibration, long_gap, 1, relocalize);
  REQUIRE(young.map_resets >= 1);
  REQUIRE(TrackedIn(young, 0, 3) == 0);
  REQUIRE(TrackedIn(young, 130, 300) == 170);
  // As the kit's ORB-SLAM2 examples on the shared sequences (reset_restart_frames 4): a new map at
  // once keeps the frames from there on; one that can start only many frames later (the object
  // masked until frame 120) leaves none (they crash).
  OrbvoOptions kit_examples;
  kit_examples.reset_restart_frames = 4;
  const RunResult at_once = RunOrbvo(f.cache, f.sequence.calibration, MaskedBetween(f, 3, 4), 1, kit_examples);
  INFO("reset at once: " << at_once.map_resets << " resets, " << at_once.TrackedFrames() << " tracked");
  REQUIRE(at_once.map_resets == 1);
  REQUIRE(TrackedIn(at_once, 0, 4) == 0);
  REQUIRE(TrackedIn(at_once, 4, 300) == 296);
  const RunResult too_late = RunOrbvo(f.cache, f.sequence.calibration, long_gap, 1, kit_examples);
  REQUIRE(too_late.map_resets >= 1);
  REQUIRE(too_late.TrackedFrames() == 0);
  REQUIRE(OrbvoOptions::LostRule::kReinit == ParseLostRule("reinit"));
  REQUIRE_THROWS_WITH(ParseLostRule("never"), "unknown lost rule 'never' (relocalize or reinit)");
}

namespace {

// Same tracked frames, the same poses bit for bit, the same resets.
bool SameRun(const RunResult& a, const RunResult& b);

}  // namespace

TEST_CASE("the tracking trace says frame by frame what tracking decided on, and changes nothing", "[orbvo]") {
  const Fixture f("static-dominant", "rgbd");
  OrbvoOptions mature;  // lost while masked, relocalised after (the test above)
  mature.reset_max_keyframes = 0;
  const TemporalMask late = MaskedBetween(f, 30, 150);
  TrackingTrace trace;
  const RunResult traced = RunOrbvo(f.cache, f.sequence.calibration, late, 1, mature, &trace);
  REQUIRE(SameRun(traced, RunOrbvo(f.cache, f.sequence.calibration, late, 1, mature)));
  REQUIRE(static_cast<int>(trace.size()) == f.sequence.Frames());
  // The first frame starts the map: a keyframe with every point.
  REQUIRE(trace[0].state == 2);
  REQUIRE(trace[0].keyframes_made == 1);
  REQUIRE(trace[0].points_made > 200);
  REQUIRE(trace[0].reference == 0);
  int keyframes = 1, searched = 0, added = 0, relocalised = 0;
  for (size_t i = 0; i < trace.size(); ++i) {
    const TrackingTraceFrame& t = trace[i];
    INFO("frame " << i << ": state " << t.state << ", " << t.inliers << " inliers, " << t.points_made << " made");
    REQUIRE(t.frame == static_cast<int>(i));
    REQUIRE((t.state == 2) == traced.frames[i].tracked);
    if (i >= 60 && i < 150) REQUIRE(t.state == 3);
    if (i == 0) continue;
    if (t.state == 2) {
      REQUIRE(t.inliers >= mature.min_tracking_inliers);
      REQUIRE(t.ref_matches > 0);  // a keyframe decision on every tracked frame
      REQUIRE(t.tracked_close + t.untracked_close <= t.keypoints);
      REQUIRE(t.ref_own <= t.ref_points);
      REQUIRE(t.ref_own_far <= t.ref_own_counted);
    } else {
      REQUIRE(t.inliers == 0);
    }
    // A frame tracked through the local map has its columns, and its inliers are the first stage's
    // and the local search's; relocalisation does not search it.
    if (t.local_points > 0) {
      ++searched;
      REQUIRE(t.local_keyframes >= 1);
      REQUIRE(t.in_view <= t.local_points);
      if (t.state == 2) REQUIRE(t.first_stage_inliers + t.local_search_inliers == t.inliers);
      added += t.local_search_inliers > 0 ? 1 : 0;
    } else if (t.state == 2) {
      ++relocalised;
    }
    if (t.points_made > 0) ++keyframes;
    REQUIRE(t.keyframes_made == keyframes);  // one more exactly where a keyframe made points
  }
  REQUIRE(keyframes > 1);
  REQUIRE(searched > 100);
  REQUIRE(added > searched / 2);  // the local search finds points the first stage did not
  REQUIRE(relocalised >= 1);      // the frame that comes back after the mask
}

TEST_CASE("with close_points_count_tracked a keyframe's 100 closest count what it tracks, as ORB-SLAM2's do",
          "[orbvo]") {
  const Fixture f("inversion", "rgbd");
  const TemporalMask always = MaskedBetween(f, 0, f.sequence.Frames());
  // The points made by each keyframe after a map's first, with its inliers.
  const auto keyframes = [&](const OrbvoOptions& options) {
    TrackingTrace trace;
    RunOrbvo(f.cache, f.sequence.calibration, always, 1, options, &trace);
    std::vector<std::pair<int, int>> made_inliers;
    for (const TrackingTraceFrame& t : trace) {
      if (t.points_made == 0 || t.ref_matches == 0) continue;  // no keyframe, or a map's first
      REQUIRE(t.tracked_close + t.untracked_close == 0);
      made_inliers.emplace_back(t.points_made, t.inliers);
    }
    return made_inliers;
  };
  OrbvoOptions orbslam2;
  orbslam2.th_depth = 15;       // the render is a small room: ThDepth nearer, so every feature is far
  orbslam2.far_points = false;  // far points are made with a neighbour, not counted among the 100
  orbslam2.close_points_count_tracked = true;
  OrbvoOptions before = orbslam2;
  before.close_points_count_tracked = false;
  // Before, a keyframe made its 100 nearest untracked features points; now the features it tracks
  // take some of the 100, and it makes the rest.
  const auto then = keyframes(before);
  REQUIRE(then.size() >= 2);
  for (const auto& [made, inliers] : then) REQUIRE(made == 100);
  const auto now = keyframes(orbslam2);
  REQUIRE(now.size() >= 2);
  for (const auto& [made, inliers] : now) {
    INFO(made << " points made, " << inliers << " inliers");
    REQUIRE(made < 100);
    REQUIRE(made >= 100 - inliers);
  }
}

namespace {

bool SameRun(const RunResult& a, const RunResult& b) {
  if (a.frames.size() != b.frames.size() || a.map_resets != b.map_resets) return false;
  for (size_t i = 0; i < a.frames.size(); ++i) {
    if (a.frames[i].tracked != b.frames[i].tracked ||
        a.frames[i].camera_to_world.matrix() != b.frames[i].camera_to_world.matrix()) {
      return false;
    }
  }
  return true;
}

TemporalMask Flipped(TemporalMask mask, int cls, int from, int to) {
  for (int f = from; f < to; ++f) mask.Set(f, cls, mask.At(f, cls) ^ 1);
  return mask;
}

}  // namespace

TEST_CASE("runs that share a prefix give RunOrbvo's results bit for bit, and share the work", "[orbvo]") {
  const Fixture f("two-class", "rgbd");
  const TemporalMask oracle = f.Oracle();
  const int frames = f.sequence.Frames();
  // Masks as the refinement makes them: the same but for one window, late or early.
  const std::vector<std::pair<TemporalMask, uint64_t>> runs = {
      {oracle, 3},
      {oracle, 3},
      {Flipped(oracle, 0, frames - 40, frames - 20), 3},
      {Flipped(oracle, 0, 30, 50), 3},
      {Flipped(oracle, 1, frames / 2, frames / 2 + 20), 3},
      {oracle, 4},
      {Flipped(oracle, 0, frames - 40, frames - 20), 4}};
  for (const SharedPrefixOptions& sharing : {SharedPrefixOptions{}, SharedPrefixOptions{7, 1}}) {
    SharedPrefixRuns shared(f.cache, f.sequence.calibration, OrbvoOptions{}, sharing);
    for (const auto& [mask, seed] : runs) {
      INFO("seed " << seed << ", checkpoints every " << sharing.checkpoint_frames);
      REQUIRE(SameRun(shared.Run(mask, seed), RunOrbvo(f.cache, f.sequence.calibration, mask, seed, OrbvoOptions{})));
    }
    const SharedPrefixStats& stats = shared.Stats();
    REQUIRE(stats.runs == 7);
    REQUIRE(stats.same_runs == 1);  // the oracle again on seed 3, right after itself
    if (sharing.max_bytes > 1) {
      // Two late windows: most of their runs came from snapshots.
      REQUIRE(stats.frames_tracked < stats.frames - 2 * (frames - 60));
      REQUIRE(stats.bytes > 0);
    } else {
      REQUIRE(stats.frames_tracked == stats.frames - frames);  // no room for a snapshot: only the repeat is saved
      REQUIRE(stats.bytes == 0);
    }
  }
}

TEST_CASE("a mask's bits on frames where its class has no feature change nothing: the same run", "[orbvo]") {
  // two-class with its second class out of the first 60 frames (no mask file: absent there).
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "maskfarm_absent_class";
  std::filesystem::remove_all(dir);
  std::filesystem::copy(SyntheticSequence("two-class", "rgbd"), dir, std::filesystem::copy_options::recursive);
  const Sequence original = ReadSequence(dir.string());
  for (int frame = 0; frame < 60; ++frame) std::filesystem::remove(original.mask_files[1][static_cast<size_t>(frame)]);
  const Fixture f(dir.string());
  SharedPrefixRuns shared(f.cache, f.sequence.calibration, OrbvoOptions{});
  const TemporalMask oracle = f.Oracle();
  TemporalMask absent_flipped = oracle;
  int absent = 0;
  for (int frame = 0; frame < f.sequence.Frames(); ++frame) {
    for (int c = 0; c < f.sequence.Classes(); ++c) {
      if (shared.ClassesPresent(frame) >> c & 1) continue;
      absent_flipped.Set(frame, c, oracle.At(frame, c) ^ 1);
      ++absent;
    }
  }
  INFO(absent << " (frame, class) pairs without a feature of the class");
  REQUIRE(absent >= 60);
  const RunResult a = shared.Run(oracle, 5);
  const RunResult b = shared.Run(absent_flipped, 5);
  REQUIRE(shared.Stats().same_runs == 1);
  REQUIRE(SameRun(a, b));
  REQUIRE(SameRun(b, RunOrbvo(f.cache, f.sequence.calibration, absent_flipped, 5, OrbvoOptions{})));
  // ... and a bit where the class is present is another run.
  REQUIRE(!SameRun(a, RunOrbvo(f.cache, f.sequence.calibration, Flipped(oracle, 1, 60, 100), 5, OrbvoOptions{})));
  std::filesystem::remove_all(dir);
}
