// ORB-SLAM2's extractor as the feature cache runs it (orbvo/orbslam2_extractor.h), and orbvo on a
// cache of it.
#include "orbvo/orbslam2_extractor.h"

#include "dataset/semantic_masks.h"
#include "dataset/sequence_reader.h"
#include "orbvo/feature_selection.h"
#include "orbvo/orbvo.h"
#include "orbvo/shared_prefixes.h"
#include "test_data.h"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>

using namespace maskfarm;

namespace {

cv::Mat Texture() {
  cv::Mat image(480, 640, CV_8U);
  cv::RNG rng(7);
  rng.fill(image, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);
  return image;
}

// Keypoints of `level` kept under set `set`.
int Kept(const OrbSlam2Extraction& e, int level, uint32_t set) {
  int n = 0;
  for (size_t i = 0; i < e.keypoints.size(); ++i) {
    if (e.keypoints[i].octave == level && (e.kept_in[i] >> set & 1u)) ++n;
  }
  return n;
}

// Corners of `level` no class of `set` covers.
int Candidates(const OrbSlam2Extraction& e, int level, uint32_t set) {
  const std::vector<uint32_t>& classes = e.corner_classes[static_cast<size_t>(level)];
  return static_cast<int>(std::count_if(classes.begin(), classes.end(), [&](uint32_t c) {
    return (MaskedSet(c, e.present) & set) == 0;
  }));
}

}  // namespace

TEST_CASE(
    "ORB-SLAM2's extractor keeps each level's share, spread over the image, and spends it outside "
    "the mask",
    "[orbvo][extractor]") {
  const cv::Mat image = Texture();
  cv::Mat left(image.size(), CV_8U, cv::Scalar(0));
  left.colRange(0, 320).setTo(255);
  const OrbSlam2Extraction e = ExtractOrbSlam2(image, {left}, 1000, "noise.png");
  REQUIRE(e.present == 1u);
  REQUIRE(e.corner_classes.size() == 8);
  int unmasked = 0, masked = 0;
  for (int level = 0; level < kOrbSlam2Levels; ++level) {
    for (uint32_t set : {0u, 1u}) {
      const int budget = OrbSlam2LevelBudget(level, 1000);
      INFO("level " << level << ", set " << set << ": budget " << budget << ", corners "
                    << Candidates(e, level, set));
      // DistributeOctTree stops splitting once it has the level's share: up to 3 nodes more.
      REQUIRE(Kept(e, level, set) >= std::min(budget, Candidates(e, level, set)));
      REQUIRE(Kept(e, level, set) <= budget + 3);
    }
    unmasked += Kept(e, level, 0);
    masked += Kept(e, level, 1);
  }
  INFO(unmasked << " keypoints unmasked, " << masked << " with the left half masked");
  REQUIRE(unmasked >=
          900);  // near the budget: the coarsest levels have fewer corners than their share
  REQUIRE(masked >= 0.9 * unmasked);  // the budget goes to the pixels the mask leaves
  int quarters[4] = {};
  for (size_t i = 0; i < e.keypoints.size(); ++i) {
    const cv::Point2f& p = e.keypoints[i].pt;
    if (e.kept_in[i] & 2u) REQUIRE(left.at<uint8_t>(cv::Point(cvRound(p.x), cvRound(p.y))) == 0);
    if (e.keypoints[i].octave == 0 && (e.kept_in[i] & 1u))
      ++quarters[(p.x < 320 ? 0 : 1) + (p.y < 240 ? 0 : 2)];
  }
  for (int q : quarters)
    REQUIRE(q >= 0.15 * Kept(e, 0, 0));  // the octree spreads, not the strongest first

  // A budget above the corners keeps every corner; no mask covering corners gives one set.
  const OrbSlam2Extraction all = ExtractOrbSlam2(
      image, {cv::Mat(), cv::Mat(image.size(), CV_8U, cv::Scalar(0))}, 1000000, "noise.png");
  REQUIRE(all.present == 0u);
  for (int level = 0; level < kOrbSlam2Levels; ++level)
    REQUIRE(Kept(all, level, 0) == Candidates(all, level, 0));
  REQUIRE(std::all_of(all.kept_in.begin(), all.kept_in.end(), [](uint16_t k) { return k == 1u; }));
}

TEST_CASE(
    "ORB-SLAM2's extractor numbers the sets of masked classes, and refuses more than 4 classes on "
    "a frame",
    "[orbvo][extractor]") {
  REQUIRE(MaskedSet(0b1010u, 0b1110u) == 0b101u);  // classes 1 and 3 of the present 1, 2, 3
  REQUIRE(MaskedSet(0b0001u, 0b1110u) == 0u);      // a class not present is no set
  REQUIRE(MaskedSet(0u, 0b1111u) == 0u);
  const cv::Mat image = Texture();
  std::vector<cv::Mat> bands;
  for (int c = 0; c < 5; ++c) {
    bands.emplace_back(image.size(), CV_8U, cv::Scalar(0));
    bands.back().rowRange(96 * c, 96 * (c + 1)).setTo(255);
  }
  REQUIRE_THROWS_WITH(ExtractOrbSlam2(image, bands, 1000, "frame-0007.png"),
                      Catch::Contains("frame-0007.png") && Catch::Contains("5 classes"));
  bands.pop_back();
  const OrbSlam2Extraction four = ExtractOrbSlam2(image, bands, 1000, "frame-0007.png");
  REQUIRE(four.present == 0b1111u);
  // With classes 0 and 2 masked (set 0b0101), nothing kept lies on their bands.
  for (size_t i = 0; i < four.keypoints.size(); ++i) {
    if (!(four.kept_in[i] >> 0b0101u & 1u)) continue;
    const cv::Point at(cvRound(four.keypoints[i].pt.x), cvRound(four.keypoints[i].pt.y));
    REQUIRE(bands[0].at<uint8_t>(at) == 0);
    REQUIRE(bands[2].at<uint8_t>(at) == 0);
  }
}

TEST_CASE(
    "a cache of ORB-SLAM2's extractor: a run takes what it kept under the run's mask, tracks, "
    "saves and shares",
    "[orbvo][extractor]") {
  FeatureCacheOptions options;
  options.extractor = FeatureCacheOptions::Extractor::kOrbSlam2;
  REQUIRE(options.Key() != FeatureCacheOptions{}.Key());
  REQUIRE(ParseExtractor(ExtractorName(options.extractor)) == options.extractor);
  REQUIRE_THROWS_WITH(ParseExtractor("sift"), Catch::Contains("sift"));

  const Sequence still = ReadSequence(SyntheticSequence("static", "rgbd"));
  const FeatureCache still_cache = FeatureCache::Build(still, options);
  REQUIRE(still_cache.Extractor() == FeatureCacheOptions::Extractor::kOrbSlam2);
  REQUIRE(still_cache.Levels() == 8);
  const RunResult steady =
      RunOrbvo(still_cache, still.calibration, TemporalMask(still.Frames(), still.Classes(), 0), 1,
               OrbvoOptions{});
  REQUIRE(steady.TrackedFrames() == still.Frames());

  const Sequence sequence = ReadSequence(SyntheticSequence("two-class", "rgbd"));
  const FeatureCache cache = FeatureCache::Build(sequence, options);
  long unmasked = 0, masked = 0, checked = 0;
  std::vector<uint32_t> none, person;
  for (int f = 0; f < sequence.Frames(); ++f) {
    const FrameFeatures& frame = cache.Frame(f);
    SelectFeatures(frame, cache.Cells(), 0u, 1000, none);
    SelectFeatures(frame, cache.Cells(), 1u, 1000, person);
    unmasked += static_cast<long>(none.size());
    masked += static_cast<long>(person.size());
    const cv::Mat mask = LoadClassMask(sequence, f, 0);
    for (uint32_t i : person) {
      if (mask.empty()) continue;
      REQUIRE(mask.at<uint8_t>(cv::Point(cvRound(frame.x[i]), cvRound(frame.y[i]))) == 0);
      ++checked;
    }
  }
  INFO(unmasked << " features unmasked, " << masked << " with the person masked");
  REQUIRE(checked > 0);
  REQUIRE(masked >= 0.9 * unmasked);

  const TemporalMask oracle = ReadOracle(sequence);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "maskfarm_orbslam2_extractor.features";
  cache.Save(path.string());
  const FeatureCache loaded = FeatureCache::Load(path.string());
  REQUIRE(loaded.Extractor() == FeatureCacheOptions::Extractor::kOrbSlam2);
  const RunResult direct = RunOrbvo(cache, sequence.calibration, oracle, 2, OrbvoOptions{});
  const RunResult mapped = RunOrbvo(loaded, sequence.calibration, oracle, 2, OrbvoOptions{});
  REQUIRE(direct.TrackedFrames() > sequence.Frames() / 2);
  REQUIRE(mapped.TrackedFrames() == direct.TrackedFrames());
  for (size_t i = 0; i < direct.frames.size(); ++i) {
    REQUIRE(mapped.frames[i].camera_to_world.matrix() == direct.frames[i].camera_to_world.matrix());
  }
  std::filesystem::remove(path);

  // Prefix sharing reads which classes a frame holds from the corners too: a run resumed from a
  // snapshot is the run from the start.
  SharedPrefixRuns shared(cache, sequence.calibration, OrbvoOptions{});
  TemporalMask later = oracle;
  for (int f = sequence.Frames() - 30; f < sequence.Frames(); ++f)
    later.Set(f, 0, !oracle.At(f, 0));
  shared.Run(oracle, 3);
  const RunResult resumed = shared.Run(later, 3);
  const RunResult fresh = RunOrbvo(cache, sequence.calibration, later, 3, OrbvoOptions{});
  REQUIRE(shared.Stats().frames_tracked < shared.Stats().frames);
  REQUIRE(resumed.TrackedFrames() == fresh.TrackedFrames());
  for (size_t i = 0; i < fresh.frames.size(); ++i) {
    REQUIRE(resumed.frames[i].camera_to_world.matrix() == fresh.frames[i].camera_to_world.matrix());
  }
}
