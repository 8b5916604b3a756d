// Every row of ../shared/refdata/README.md: what evo and TUM's evaluate_ate.py report on real
// SLAM trajectories, reproduced from the files at test time.
#include "evaluation/trajectory_evaluation.h"
#include "evaluation/trajectory_io.h"
#include "shared_data.h"

#include <catch2/catch.hpp>

#include <cstdio>

using namespace maskfarm;

namespace {

std::string Fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

struct ReferenceRow {
  const char* gt;
  const char* est;
  TrajectoryFormat format;
  AssociationKind association;
  double max_dt;
  AlignmentKind alignment;
  size_t pairs;
  const char *rmse, *mean, *median, *max;
  const char* scale;  // 5 decimals, or nullptr when the README gives none
};

const ReferenceRow kRows[] = {
    {"fr2_desk_groundtruth.txt", "fr2_desk_ORB.txt", TrajectoryFormat::kTum, AssociationKind::kTum,
     0.02, AlignmentKind::kSe3, 2223, "0.008144", "0.007514", "0.007432", "0.024329", nullptr},
    {"fr2_desk_groundtruth.txt", "fr2_desk_ORB.txt", TrajectoryFormat::kTum,
     AssociationKind::kNearest, 0.01, AlignmentKind::kSe3, 2174, "0.008119", "0.007492",
     "0.007415", "0.024300", nullptr},
    {"fr2_desk_groundtruth.txt", "fr2_desk_ORB.txt", TrajectoryFormat::kTum,
     AssociationKind::kNearest, 0.01, AlignmentKind::kSim3, 2174, "0.006123", "0.005586",
     "0.005305", "0.021477", "0.99697"},
    {"fr2_desk_groundtruth.txt", "fr2_desk_ORB_kf_mono.txt", TrajectoryFormat::kTum,
     AssociationKind::kNearest, 0.02, AlignmentKind::kSim3, 122, "0.007900", "0.007251",
     "0.007146", "0.015766", "2.22834"},
    {"fr2_desk_groundtruth.txt", "fr2_desk_ORB_kf_mono.txt", TrajectoryFormat::kTum,
     AssociationKind::kTum, 0.02, AlignmentKind::kSe3, 122, "0.948813", "0.928994", "0.910194",
     "1.384456", nullptr},
    {"freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-rgbdslam.txt", TrajectoryFormat::kTum,
     AssociationKind::kTum, 0.02, AlignmentKind::kSe3, 786, "0.013473", "0.012029", "0.011176",
     "0.034727", nullptr},
    {"freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-ORB_kf_mono.txt", TrajectoryFormat::kTum,
     AssociationKind::kNearest, 0.01, AlignmentKind::kSim3, 32, "0.009755", "0.008219",
     "0.007909", "0.027924", "1.10562"},
    {"KITTI_00_gt.txt", "KITTI_00_ORB.txt", TrajectoryFormat::kKitti, AssociationKind::kIndex, 0,
     AlignmentKind::kSe3, 4541, "1.303450", "1.156997", "1.065625", "3.587949", nullptr},
    {"KITTI_00_gt.txt", "KITTI_00_ORB.txt", TrajectoryFormat::kKitti, AssociationKind::kIndex, 0,
     AlignmentKind::kSim3, 4541, "0.937709", "0.872693", "0.844691", "2.693500", "1.00470"},
    {"KITTI_00_gt.txt", "KITTI_00_ORB.txt", TrajectoryFormat::kKitti, AssociationKind::kIndex, 0,
     AlignmentKind::kNone, 4541, "7.790289", "7.011750", "6.801632", "13.458509", nullptr},
};

}  // namespace

TEST_CASE("ATE on the reference trajectories equals evo and evaluate_ate.py", "[evaluation][refdata]") {
  for (const ReferenceRow& row : kRows) {
    const auto gt_path = SharedFile(std::string("refdata/trajectories/") + row.gt);
    const auto est_path = SharedFile(std::string("refdata/trajectories/") + row.est);
    if (!gt_path || !est_path) return;
    EvaluationOptions options;
    options.association = row.association;
    options.max_dt = row.association == AssociationKind::kIndex ? -1 : row.max_dt;
    options.alignment = row.alignment;
    // As maskfarm eval reads them: TUM's tools keep the last pose of a stamp, evo every pose.
    const DuplicateStamps duplicates = row.association == AssociationKind::kTum
                                           ? DuplicateStamps::kKeepLast
                                           : DuplicateStamps::kKeepAll;
    const Trajectory gt = ReadTrajectory(*gt_path, row.format, "", duplicates);
    const Trajectory est = ReadTrajectory(*est_path, row.format, "", duplicates);
    const TrajectoryEvaluation result = EvaluateTrajectory(gt, est, options);
    INFO(row.gt << " vs " << row.est << ", " << AssociationName(row.association) << " "
                << row.max_dt << ", " << AlignmentName(row.alignment));
    REQUIRE(result.Matched() == row.pairs);
    REQUIRE(result.ate.has_value());
    CHECK(Fixed(result.ate->rmse, 6) == row.rmse);
    CHECK(Fixed(result.ate->mean, 6) == row.mean);
    CHECK(Fixed(result.ate->median, 6) == row.median);
    CHECK(Fixed(result.ate->max, 6) == row.max);
    if (row.scale) CHECK(Fixed(result.alignment.scale, 5) == row.scale);
  }
}

TEST_CASE("tracking rate counts the frames of rgb.txt that got a pose", "[evaluation][refdata]") {
  const auto frames_path = SharedFile("refdata/trajectories/freiburg1_xyz-rgb.txt");
  const auto est_path = SharedFile("refdata/trajectories/freiburg1_xyz-rgbdslam.txt");
  if (!frames_path || !est_path) return;
  // The file's third header line has no '#'; it must be skipped, not read as a frame.
  const std::vector<double> frames = ReadFrameStamps(*frames_path);
  REQUIRE(frames.size() == 798);
  const TrackingStats stats = CountTrackedFrames(frames, ReadTumTrajectory(*est_path), 0.02);
  // 788 poses, but four pairs of them fall nearest to the same frame: 784 frames have a pose.
  REQUIRE(stats.frames == 798);
  REQUIRE(stats.tracked == 784);
  REQUIRE(stats.Rate() == Approx(784.0 / 798.0));
}

TEST_CASE("a duplicate ground-truth stamp is resolved as each reference tool does",
          "[evaluation][refdata]") {
  const auto gt_path = SharedFile("refdata/trajectories/fr2_desk_groundtruth.txt");
  if (!gt_path) return;
  REQUIRE_THROWS_WITH(ReadTumTrajectory(*gt_path),
                      Catch::Contains("fr2_desk_groundtruth.txt:10863: duplicate timestamp"));
  const Trajectory last = ReadTumTrajectory(*gt_path, DuplicateStamps::kKeepLast);
  const Trajectory first = ReadTumTrajectory(*gt_path, DuplicateStamps::kKeepFirst);
  REQUIRE(last.Size() == first.Size());
  REQUIRE(last.warnings.size() == 1);
  REQUIRE_THAT(last.warnings[0], Catch::Contains(":10862:"));
  REQUIRE_THAT(first.warnings[0], Catch::Contains(":10863:"));
}
