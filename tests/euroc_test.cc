// EuRoC as recorded: an unrectified grey pair with lens distortion and ground truth of the body.
// The synthetic EuRoC-layout scenes (maskfarm synth --layout euroc) carry the truth of all of it,
// so rectification, T_BS and monocular initialisation are checked against known values, and
// against the same scene written as a rectified TUM-layout stereo sequence.
#include "annotator/planned_run.h"
#include "annotator/run_scoring.h"
#include "dataset/sequence_reader.h"
#include "dataset/stereo_rectification.h"
#include "farm_fixture.h"
#include "orbvo/orbvo.h"
#include "run_command.h"
#include "synth/euroc_layout.h"
#include "test_data.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace maskfarm;
namespace fs = std::filesystem;

namespace {

RunScore Track(const Sequence& sequence, SensorMode mode) {
  FeatureCacheOptions options;
  options.mode = mode;
  const FeatureCache cache = FeatureCache::Build(sequence, options);
  const TemporalMask none(sequence.Frames(), sequence.Classes(), 0);
  const RunResult run = RunOrbvo(cache, sequence.calibration, none, 1, OrbvoOptions{});
  return ScoreRun(sequence, ReadGroundTruth(sequence), run, ScoringOptions::For(sequence, mode, std::nullopt));
}

}  // namespace

TEST_CASE("EuRoC layout: the pair is rectified, T_BS applied, and it tracks as its TUM-layout twin", "[dataset][euroc]") {
  const Sequence raw = ReadSequence(StaticEurocSequence());
  REQUIRE(raw.layout == SequenceLayout::kEuroc);
  REQUIRE(raw.rig.has_value());
  REQUIRE(raw.default_mode == SensorMode::kMono);
  REQUIRE_FALSE(raw.Supports(SensorMode::kStereo));  // not before rectification
  REQUIRE(raw.calibration.distortion.size() == 4);
  // The rectified baseline is the distance between the two cameras the scene was rendered with.
  const StereoRectification rect = ComputeRectification(*raw.rig);
  const double baseline = synth::EurocOptions{}.RightInLeft(0.1).translation().norm();
  REQUIRE(rect.calibration.baseline == Approx(baseline).epsilon(1e-6));
  REQUIRE(rect.calibration.distortion.empty());

  const fs::path folder = fs::temp_directory_path() / "maskfarm_euroc_test" / "rectified";
  fs::remove_all(folder);
  const Sequence rectified = RectifyStereo(raw, folder.string());
  REQUIRE(rectified.Supports(SensorMode::kStereo));
  REQUIRE(fs::exists(folder / "complete"));
  // Ground truth: the body's poses times T_BS times the rectifying turn are the rendered camera's
  // positions, and its orientations up to that one constant turn.
  const Sequence twin = ReadSequence(SyntheticSequence("static", "stereo"));
  const Trajectory truth = ReadGroundTruth(twin), camera = ReadGroundTruth(rectified);
  REQUIRE(camera.Size() == truth.Size());
  const Eigen::Matrix3d turn = truth.orientations[0].toRotationMatrix().transpose() * camera.orientations[0].toRotationMatrix();
  for (size_t i = 0; i < truth.Size(); ++i) {
    REQUIRE((camera.positions[i] - truth.positions[i]).norm() < 1e-6);
    const Eigen::Matrix3d relative = truth.orientations[i].toRotationMatrix().transpose() * camera.orientations[i].toRotationMatrix();
    REQUIRE((relative - turn).norm() < 1e-6);
  }
  REQUIRE((turn - rect.rectified_in_left.linear()).norm() < 1e-6);

  // Stereo on the rectified pair tracks as the rectified twin does; monocular initialises.
  const RunScore stereo = Track(rectified, SensorMode::kStereo), twin_stereo = Track(twin, SensorMode::kStereo);
  INFO("EuRoC stereo: TR " << stereo.tracking_rate << " ATE " << *stereo.ate_rmse << "; TUM twin: TR "
                           << twin_stereo.tracking_rate << " ATE " << *twin_stereo.ate_rmse);
  REQUIRE(stereo.tracking_rate >= 0.95);
  REQUIRE(*stereo.ate_rmse < 0.015);
  REQUIRE(*stereo.ate_rmse < 3 * *twin_stereo.ate_rmse + 0.005);
  const RunScore mono = Track(raw, SensorMode::kMono);
  INFO("EuRoC mono: TR " << mono.tracking_rate << " ATE " << *mono.ate_rmse);
  REQUIRE(mono.tracking_rate > 0.8);
  REQUIRE(*mono.ate_rmse < 0.02);
}

TEST_CASE("annotate runs an EuRoC pair in stereo through its rectified copy, and records the recording", "[farm][euroc]") {
  const fs::path root = fs::temp_directory_path() / "maskfarm_euroc_test" / "farm";
  fs::remove_all(root);
  fs::create_directories(root / "dataset");
  fs::create_directory_symlink(SmallEurocSequence(), root / "dataset" / "late-mover-euroc");
  std::ofstream(root / "farm.json") << R"({"samples": 3, "runs": 1, "k0": 10, "k1": 10, "mode": "stereo"})";
  const std::string db = (root / "labels.sqlite").string();
  const CommandResult r = RunMaskfarm("annotate " + (root / "dataset").string() + " --db " + db + " --config " +
                                      (root / "farm.json").string() + " --jobs 2 --quiet");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  const Database d(db, Database::Mode::kReadOnly);
  const auto sequence = d.FindSequence("late-mover-euroc");
  REQUIRE(sequence->stage == SequenceStage::kLabelled);
  REQUIRE(sequence->images.front().rfind("mav0/cam0/data/", 0) == 0);  // the recording's frames
  for (const auto& run : d.Runs("late-mover-euroc")) {
    INFO(RunKindName(run.kind) << " " << run.item << " " << run.stderr_tail);
    REQUIRE((run.status == RunStatus::kOk || (run.status == RunStatus::kLost && run.tracked == 0)));
    if (run.item == kNoMaskItem) REQUIRE(run.tracked > 80);  // of 90: stereo tracks from the first frame
  }
  // The rectified copy was made once, into the feature caches' folder.
  int copies = 0;
  for (const auto& entry : fs::directory_iterator(db + ".work/cache")) {
    copies += entry.path().filename().string().rfind("rectified-late-mover-euroc-", 0) == 0;
  }
  REQUIRE(copies == 1);
}
