#include "evaluation/trajectory_evaluation.h"
#include "evaluation/trajectory_io.h"
#include "evaluation/usm.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

using namespace maskfarm;
namespace fs = std::filesystem;

namespace {

// A hand-held-camera-like path: a wobbly loop with height changes, never collinear.
Trajectory RandomTrajectory(std::mt19937_64& rng, size_t n) {
  std::normal_distribution<double> jitter(0.0, 0.002);
  Trajectory t;
  for (size_t i = 0; i < n; ++i) {
    const double a = 0.01 * static_cast<double>(i);
    t.Add(100.0 + 0.033 * static_cast<double>(i),
          Eigen::Vector3d(std::cos(a) + jitter(rng), std::sin(1.3 * a) + jitter(rng),
                          0.3 * std::sin(0.7 * a) + jitter(rng)),
          Eigen::Quaterniond::UnitRandom());
  }
  return t;
}

fs::path WriteFile(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "maskfarm_eval_test";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

const char* kPose = " 0 0 0 0 0 0 1\n";

}  // namespace

TEST_CASE("a trajectory moved by a random Sim(3) aligns back onto itself", "[evaluation]") {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> uniform(0.2, 5.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Trajectory gt = RandomTrajectory(rng, 300);
    const Eigen::Matrix3d rotation = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const Eigen::Vector3d translation(uniform(rng), -uniform(rng), uniform(rng));
    const double scale = uniform(rng);
    Trajectory est = gt;
    for (auto& p : est.positions) p = scale * rotation * p + translation;

    EvaluationOptions options;
    options.alignment = AlignmentKind::kSim3;
    const TrajectoryEvaluation sim3 = EvaluateTrajectory(gt, est, options);
    REQUIRE(sim3.Matched() == 300);
    REQUIRE(sim3.ate->rmse < 1e-9);
    REQUIRE(sim3.alignment.scale == Approx(1.0 / scale).epsilon(1e-9));

    // Rigid motion only: SE(3) recovers it exactly as well, and Sim(3) finds scale 1.
    Trajectory rigid = gt;
    for (auto& p : rigid.positions) p = rotation * p + translation;
    options.alignment = AlignmentKind::kSe3;
    REQUIRE(EvaluateTrajectory(gt, rigid, options).ate->rmse < 1e-9);
    options.alignment = AlignmentKind::kSim3;
    REQUIRE(EvaluateTrajectory(gt, rigid, options).alignment.scale == Approx(1.0).epsilon(1e-9));
    // Without alignment the offset is the error.
    options.alignment = AlignmentKind::kNone;
    REQUIRE(EvaluateTrajectory(gt, rigid, options).ate->rmse > 0.1);
  }
}

TEST_CASE("isotropic noise of known sigma gives RMSE sqrt(3) sigma", "[evaluation]") {
  std::mt19937_64 rng(3);
  const Trajectory gt = RandomTrajectory(rng, 20000);
  for (double sigma : {0.001, 0.01, 0.05}) {
    std::normal_distribution<double> noise(0.0, sigma);
    Trajectory est = gt;
    for (auto& p : est.positions) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const TrajectoryEvaluation result = EvaluateTrajectory(gt, est, EvaluationOptions{});
    INFO("sigma " << sigma);
    // The RMSE of 3-D Gaussian noise is sqrt(3) sigma; with 20,000 samples its estimate has a
    // relative standard deviation of about 0.4 %, so 2 % is a five-sigma bound.
    REQUIRE(result.ate->rmse == Approx(std::sqrt(3.0) * sigma).epsilon(0.02));
    // Mean of a chi distribution with 3 degrees of freedom: 2 sqrt(2/pi) sigma.
    REQUIRE(result.ate->mean == Approx(2.0 * std::sqrt(2.0 / M_PI) * sigma).epsilon(0.02));
  }
}

TEST_CASE("too few pairs and degenerate configurations give a status, never NaN", "[evaluation]") {
  Trajectory gt, est;
  for (int i = 0; i < 2; ++i) {
    gt.Add(i, Eigen::Vector3d(i, 0, 0), Eigen::Quaterniond::Identity());
    est.Add(i, Eigen::Vector3d(i, 1, 0), Eigen::Quaterniond::Identity());
  }
  TrajectoryEvaluation r = EvaluateTrajectory(gt, est, EvaluationOptions{});
  REQUIRE(r.alignment.status == AlignmentStatus::kTooFewPairs);
  REQUIRE_FALSE(r.ate.has_value());

  Trajectory line_gt, line_est, static_est;
  for (int i = 0; i < 50; ++i) {
    line_gt.Add(i, Eigen::Vector3d(0.1 * i, 0.2 * i, 0), Eigen::Quaterniond::Identity());
    line_est.Add(i, Eigen::Vector3d(0.1 * i, 0.2 * i, 0.05), Eigen::Quaterniond::Identity());
    static_est.Add(i, Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond::Identity());
  }
  for (AlignmentKind kind : {AlignmentKind::kSe3, AlignmentKind::kSim3}) {
    EvaluationOptions options;
    options.alignment = kind;
    r = EvaluateTrajectory(line_gt, line_est, options);
    REQUIRE(r.alignment.status == AlignmentStatus::kDegenerate);
    REQUIRE_FALSE(r.ate.has_value());
    r = EvaluateTrajectory(line_gt, static_est, options);
    REQUIRE(r.alignment.status == AlignmentStatus::kDegenerate);
    REQUIRE(std::isfinite(r.alignment.scale));
  }
  // No estimate at all.
  r = EvaluateTrajectory(line_gt, Trajectory{}, EvaluationOptions{});
  REQUIRE(r.Matched() == 0);
  REQUIRE_FALSE(r.ate.has_value());
}

TEST_CASE("TUM association is one to one, closest first, and evo's is nearest per pose",
          "[evaluation]") {
  const std::vector<double> ref = {1.00, 1.03, 1.06, 2.00};
  const std::vector<double> est = {1.01, 1.015, 1.05, 3.00};
  // TUM: (1.00, 1.01) and (1.06, 1.05) at 0.01 first, then (1.03, 1.015) at 0.015.
  REQUIRE(AssociateTum(ref, est, 0.02) == Matches{{0, 0}, {1, 1}, {2, 2}});
  // With a tighter window 1.015 has no partner left.
  REQUIRE(AssociateTum(ref, est, 0.012) == Matches{{0, 0}, {2, 2}});
  // evo: each estimate to its nearest reference stamp, reuse allowed, |dt| <= max_dt.
  REQUIRE(AssociateNearest(ref, est, 0.02) == Matches{{0, 0}, {0, 1}, {2, 2}});
  REQUIRE(AssociateByIndex(3, 3).size() == 3);
  REQUIRE_THROWS_WITH(AssociateByIndex(3, 4), Catch::Contains("4 vs 3"));
}

TEST_CASE("USM and lambda follow the paper", "[evaluation]") {
  REQUIRE(Usm(1.0, 0.01, 10.0) == Approx(std::exp(-0.1)));
  REQUIRE(Usm(0.5, 0.0, 10.0) == 0.5);
  REQUIRE(RunUsm(0.0, std::nullopt, 10.0) == 0.0);
  REQUIRE_FALSE(RunUsm(0.3, std::nullopt, 10.0).has_value());
  REQUIRE(DefaultLambda(DatasetKind::kIndoor) == 10.0);
  REQUIRE(DefaultLambda(DatasetKind::kKitti) == 0.1);
  REQUIRE(LambdaFromMeanAte({0.01, 0.03}) == Approx(5.0));
  REQUIRE_THROWS(LambdaFromMeanAte({}));
  REQUIRE_THROWS(LambdaFromMeanAte({0.0}));
}

TEST_CASE("TUM files: comments, header lines and round trip", "[evaluation][io]") {
  const fs::path path = WriteFile("ok.txt", "# comment\ntimestamp tx ty tz qx qy qz qw\n\n"
                                            "1.5 1 2 3 0 0 0 1\n2.5 4 5 6 0 0 0.7071068 0.7071068\n");
  const Trajectory t = ReadTumTrajectory(path.string());
  REQUIRE(t.Size() == 2);
  REQUIRE(t.positions[1] == Eigen::Vector3d(4, 5, 6));
  REQUIRE(t.orientations[1].z() == Approx(std::sqrt(0.5)));
  const fs::path copy = WriteFile("copy.txt", "");
  WriteTumTrajectory(copy.string(), t);
  const Trajectory back = ReadTumTrajectory(copy.string());
  REQUIRE(back.stamps == t.stamps);
  REQUIRE(back.positions == t.positions);
}

TEST_CASE("bad trajectory files are errors naming file and line", "[evaluation][io]") {
  auto error_of = [](const std::string& name, const std::string& text) {
    try {
      ReadTumTrajectory(WriteFile(name, text).string());
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  REQUIRE_THAT(error_of("empty.txt", ""), Catch::Contains("empty.txt: no data lines"));
  REQUIRE_THAT(error_of("comments.txt", "# only\n# comments\n"), Catch::Contains("no data lines"));
  REQUIRE_THAT(error_of("nan.txt", std::string("1") + kPose + "2 nan 0 0 0 0 0 1\n"),
               Catch::Contains("nan.txt:2: value 2 is nan, not a finite number"));
  REQUIRE_THAT(error_of("cols.txt", std::string("1") + kPose + "2 0 0 0 0 0 1\n"),
               Catch::Contains("cols.txt:2: expected 8 values"));
  REQUIRE_THAT(error_of("word.txt", std::string("1") + kPose + "2 0 0 x 0 0 0 1\n"),
               Catch::Contains("word.txt:2: value 4 'x' is not a number"));
  REQUIRE_THAT(error_of("unsorted.txt", std::string("2") + kPose + "1" + kPose),
               Catch::Contains("unsorted.txt:2: timestamp 1 is earlier"));
  REQUIRE_THAT(error_of("dup.txt", std::string("1") + kPose + "1" + kPose),
               Catch::Contains("dup.txt:2: duplicate timestamp 1 (also on line 1)"));
  REQUIRE_THAT(error_of("quat.txt", "1 0 0 0 0 0 0 0\n"),
               Catch::Contains("quat.txt:1: orientation quaternion has norm 0"));
  REQUIRE_THAT(error_of("missing/none.txt", ""), Catch::Contains("cannot open"));
}

TEST_CASE("KITTI poses with and without times, and EuRoC CSV", "[evaluation][io]") {
  const std::string pose = "1 0 0 0.5 0 1 0 0.25 0 0 1 2\n";
  const fs::path poses = WriteFile("poses.txt", pose + pose);
  const Trajectory plain = ReadKittiTrajectory(poses.string());
  REQUIRE_FALSE(plain.has_stamps);
  REQUIRE(plain.positions[0] == Eigen::Vector3d(0.5, 0.25, 2));
  const Trajectory stamped =
      ReadKittiTrajectory(poses.string(), WriteFile("times.txt", "0.0\n0.1\n").string());
  REQUIRE(stamped.stamps == std::vector<double>{0.0, 0.1});
  REQUIRE_THROWS_WITH(ReadKittiTrajectory(poses.string(), WriteFile("t3.txt", "0\n1\n2\n").string()),
                      Catch::Contains("3 stamps for the 2 poses"));
  REQUIRE_THROWS_WITH(ReadKittiTrajectory(WriteFile("k11.txt", "1 0 0 0 0 1 0 0 0 0 1\n").string()),
                      Catch::Contains("k11.txt:1: expected 12 values"));

  const fs::path euroc = WriteFile(
      "data.csv",
      "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],"
      "q_RS_z [],v_x,v_y,v_z,bwx,bwy,bwz,bax,bay,baz\n"
      "1403636579758555392,4.688,-1.786,0.783,0.534,-0.153,-0.827,-0.082,0,0,0,0,0,0,0,0,0\n"
      "1403636579763555584,4.688,-1.786,0.787,0.534,-0.153,-0.827,-0.082,0,0,0,0,0,0,0,0,0\n");
  const Trajectory e = ReadEurocTrajectory(euroc.string());
  REQUIRE(e.Size() == 2);
  REQUIRE(e.stamps[0] == Approx(1403636579.758555392));
  REQUIRE(e.stamps[1] - e.stamps[0] == Approx(0.005).margin(1e-6));
  REQUIRE(e.orientations[0].w() == Approx(0.534 / std::sqrt(0.534 * 0.534 + 0.153 * 0.153 +
                                                            0.827 * 0.827 + 0.082 * 0.082)));
}

// tests/data/duplicate_stamps (made by make_files.py there, which says how): the estimate is the
// ground truth moved by a rigid transform T, except that the stamp 1.502 s appears twice (17-digit
// stamps that round to the same double, as in evo's V102.txt) with the poses T(p + d) and T(p - d),
// |d| = 5 cm; the ground truth repeats 1.500 s with a copy 5 m off; one estimated pose has no
// ground truth within 10 ms. evo (file_interface reads every line; sync.associate_trajectories
// pairs each pose of the shorter trajectory with np.argmin of |dt| over the longer, the first of
// equal stamps, when <= 0.01 s) makes 22 pairs: 20 exact, the two duplicates each |d| away. The +d
// and -d cancel in Umeyama's means and cross-covariance, so the SE(3) alignment is T exactly, and:
// RMSE = 0.05 sqrt(2/22), mean = 0.1/22, median 0, max 0.05.
TEST_CASE("duplicate stamps are kept and associated as evo does", "[evaluation][io]") {
  const std::string dir = std::string(MASKFARM_SOURCE_DIR) + "/tests/data/duplicate_stamps/";
  REQUIRE_THROWS_WITH(ReadTumTrajectory(dir + "est.txt"), Catch::Contains("est.txt:13: duplicate timestamp"));
  const Trajectory reference = ReadTumTrajectory(dir + "gt.txt", DuplicateStamps::kKeepAll);
  const Trajectory estimate = ReadTumTrajectory(dir + "est.txt", DuplicateStamps::kKeepAll);
  REQUIRE(reference.Size() == 202);
  REQUIRE(estimate.Size() == 23);
  REQUIRE(estimate.warnings.size() == 1);
  REQUIRE_THAT(estimate.warnings[0], Catch::Contains("est.txt:13: duplicate timestamp 1.502e+00 (also on line 12)"));
  EvaluationOptions options;
  options.association = AssociationKind::kNearest;
  options.alignment = AlignmentKind::kSe3;
  const TrajectoryEvaluation e = EvaluateTrajectory(reference, estimate, options);
  REQUIRE(e.Matched() == 22);
  REQUIRE(e.ate.has_value());
  CHECK(e.ate->rmse == Approx(0.05 * std::sqrt(2.0 / 22)).margin(1e-8));
  CHECK(e.ate->mean == Approx(0.1 / 22).margin(1e-8));
  CHECK(e.ate->median == Approx(0.0).margin(1e-8));
  CHECK(e.ate->max == Approx(0.05).margin(1e-8));
  // Keeping one pose of each stamp instead is what TUM's tools do, and gives another answer.
  const Trajectory first = ReadTumTrajectory(dir + "est.txt", DuplicateStamps::kKeepFirst);
  REQUIRE(EvaluateTrajectory(reference, first, options).Matched() == 21);
}
