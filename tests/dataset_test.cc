#include "dataset/semantic_masks.h"
#include "dataset/sequence_reader.h"
#include "orbvo/feature_cache.h"
#include "test_data.h"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

using namespace maskfarm;
namespace fs = std::filesystem;

namespace {

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "maskfarm_dataset_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void Write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

void WriteImage(const fs::path& path, int width = 64, int height = 48, int type = CV_8UC1) {
  fs::create_directories(path.parent_path());
  cv::Mat image(height, width, type, cv::Scalar::all(128));
  cv::imwrite(path.string(), image);
}

// A small TUM RGB-D folder: depth stamps a few ms off the rgb ones, as in the real recordings.
fs::path TumFolder(const std::string& name) {
  const fs::path dir = Scratch(name);
  std::string rgb = "# color images\n# timestamp filename\n", depth = "# depth maps\n";
  for (int i = 0; i < 5; ++i) {
    const std::string stamp = std::to_string(100 + i) + ".000000";
    const std::string depth_stamp = std::to_string(100 + i) + ".004000";
    rgb += stamp + " rgb/" + stamp + ".png\n";
    depth += depth_stamp + " depth/" + depth_stamp + ".png\n";
    WriteImage(dir / "rgb" / (stamp + ".png"), 640, 480, CV_8UC3);
    WriteImage(dir / "depth" / (depth_stamp + ".png"), 640, 480, CV_16UC1);
  }
  Write(dir / "rgb.txt", rgb);
  Write(dir / "depth.txt", depth);
  return dir;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("TUM folders: rgb/depth association, TUM intrinsics by name, ground truth", "[dataset]") {
  const fs::path dir = TumFolder("rgbd_dataset_freiburg1_xyz");
  Write(dir / "groundtruth.txt", "100.0 0 0 0 0 0 0 1\n");
  const Sequence s = ReadSequence(dir.string());
  REQUIRE(s.layout == SequenceLayout::kTum);
  REQUIRE(s.Frames() == 5);
  REQUIRE(fs::path(s.frames[2].depth).filename() == "102.004000.png");
  REQUIRE(s.calibration.fx == Approx(517.3));
  REQUIRE(s.default_mode == SensorMode::kRgbd);
  REQUIRE_FALSE(s.groundtruth.empty());
  REQUIRE(s.mask_source == MaskSource::kNone);
}

TEST_CASE("a TUM folder without calibration is refused, naming what is missing", "[dataset]") {
  const fs::path dir = TumFolder("my_recording");
  REQUIRE_THAT(ErrorOf([&] { ReadSequence(dir.string()); }),
               Catch::Contains("calibration.json: calibration missing"));
}

TEST_CASE("missing, corrupt and mis-sized files are errors naming the file", "[dataset]") {
  const fs::path dir = TumFolder("rgbd_dataset_freiburg3_walking");
  fs::remove(dir / "rgb" / "103.000000.png");
  REQUIRE_THAT(ErrorOf([&] { ReadSequence(dir.string()); }),
               Catch::Contains("103.000000.png: missing image"));

  const fs::path corrupt = TumFolder("rgbd_dataset_freiburg3_corrupt");
  Write(corrupt / "rgb" / "102.000000.png", "not a png at all");
  const Sequence s = ReadSequence(corrupt.string());
  REQUIRE_THAT(ErrorOf([&] { FeatureCache::Build(s, FeatureCacheOptions{}); }),
               Catch::Contains("102.000000.png: missing or unreadable image"));

  const fs::path small = TumFolder("rgbd_dataset_freiburg3_small");
  WriteImage(small / "rgb" / "101.000000.png", 320, 240, CV_8UC3);
  REQUIRE_THAT(ErrorOf([&] { FeatureCache::Build(ReadSequence(small.string()), FeatureCacheOptions{}); }),
               Catch::Contains("101.000000.png: image is 320x240, calibration says 640x480"));

  const fs::path masks = TumFolder("rgbd_dataset_freiburg3_masks");
  WriteImage(masks / "masks" / "person" / "100.000000.png", 320, 240);
  const Sequence with_masks = ReadSequence(masks.string());
  REQUIRE(with_masks.classes == std::vector<std::string>{"person"});
  REQUIRE(with_masks.frames_without_masks == 4);  // only frame 0 has a mask file
  REQUIRE_THAT(ErrorOf([&] { LoadClassMask(with_masks, 0, 0); }),
               Catch::Contains("100.000000.png: mask is 320x240, calibration says 640x480"));
  REQUIRE(LoadClassMask(with_masks, 1, 0).empty());  // no file: the class is absent
}

TEST_CASE("frame lists that disagree are refused", "[dataset]") {
  const fs::path dir = TumFolder("rgbd_dataset_freiburg2_lists");
  Write(dir / "right.txt", "100.000000 rgb/100.000000.png\n");
  REQUIRE_THAT(ErrorOf([&] { ReadSequence(dir.string()); }),
               Catch::Contains("right.txt: 1 frames, rgb.txt has 5"));
  const fs::path unsorted = TumFolder("rgbd_dataset_freiburg2_unsorted");
  Write(unsorted / "rgb.txt", "101.0 rgb/101.000000.png\n100.0 rgb/100.000000.png\n");
  REQUIRE_THAT(ErrorOf([&] { ReadSequence(unsorted.string()); }),
               Catch::Contains("rgb.txt:2: timestamp 100.0 is not after the previous one"));
}

TEST_CASE("label images with classes.json give per-class masks", "[dataset]") {
  const fs::path dir = TumFolder("rgbd_dataset_freiburg3_labels");
  Write(dir / "classes.json", R"({"1": "person", "2": "car", "3": "person"})");
  cv::Mat labels(480, 640, CV_8U, cv::Scalar(0));
  labels(cv::Rect(0, 0, 10, 10)).setTo(3);
  labels(cv::Rect(100, 100, 5, 5)).setTo(2);
  cv::imwrite((dir / "labels" / "100.000000.png").string(), labels);
  fs::create_directories(dir / "labels");
  cv::imwrite((dir / "labels" / "100.000000.png").string(), labels);
  const Sequence s = ReadSequence(dir.string());
  REQUIRE(s.mask_source == MaskSource::kLabelImage);
  REQUIRE(s.classes == std::vector<std::string>{"car", "person"});
  REQUIRE(cv::countNonZero(LoadClassMask(s, 0, 1)) == 100);
  REQUIRE(cv::countNonZero(LoadClassMask(s, 0, 0)) == 25);
  REQUIRE(s.frames_without_masks == 4);
}

TEST_CASE("KITTI odometry and EuRoC folders", "[dataset]") {
  const fs::path root = Scratch("kitti");
  const fs::path seq = root / "sequences" / "07";
  Write(seq / "times.txt", "0.0\n0.1\n0.2\n");
  Write(seq / "calib.txt",
        "P0: 718.856 0 607.1928 0 0 718.856 185.2157 0 0 0 1 0\n"
        "P1: 718.856 0 607.1928 -386.1448 0 718.856 185.2157 0 0 0 1 0\n");
  for (int i = 0; i < 3; ++i) {
    WriteImage(seq / "image_0" / ("00000" + std::to_string(i) + ".png"), 1241, 376);
    WriteImage(seq / "image_1" / ("00000" + std::to_string(i) + ".png"), 1241, 376);
  }
  Write(root / "poses" / "07.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 1\n1 0 0 0 0 1 0 0 0 0 1 2\n");
  const std::vector<Sequence> found = FindSequences(root.string());
  REQUIRE(found.size() == 1);
  const Sequence& k = found[0];
  REQUIRE(k.layout == SequenceLayout::kKitti);
  REQUIRE(k.default_mode == SensorMode::kStereo);
  REQUIRE(k.calibration.baseline == Approx(0.537165).epsilon(1e-5));
  REQUIRE(k.calibration.width == 1241);
  REQUIRE(k.groundtruth_format == TrajectoryFormat::kKitti);
  fs::remove(seq / "calib.txt");
  REQUIRE_THAT(ErrorOf([&] { ReadSequence(seq.string()); }), Catch::Contains("calib.txt: calibration missing"));

  const fs::path euroc = Scratch("MH_01_easy");
  Write(euroc / "mav0" / "cam0" / "data.csv",
        "#timestamp [ns],filename\n1403636579763555584,1403636579763555584.png\n"
        "1403636579813555456,1403636579813555456.png\n");
  WriteImage(euroc / "mav0" / "cam0" / "data" / "1403636579763555584.png", 752, 480);
  WriteImage(euroc / "mav0" / "cam0" / "data" / "1403636579813555456.png", 752, 480);
  Write(euroc / "mav0" / "cam0" / "sensor.yaml",
        "sensor_type: camera\nresolution: [752, 480]\nintrinsics: [458.654, 457.296, 367.215, 248.375]\n"
        "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n");
  const Sequence e = ReadSequence(euroc.string());
  REQUIRE(e.layout == SequenceLayout::kEuroc);
  REQUIRE(e.Frames() == 2);
  REQUIRE(e.frames[1].stamp - e.frames[0].stamp == Approx(0.05).margin(1e-6));
  REQUIRE(e.calibration.fx == Approx(458.654));
  REQUIRE(e.calibration.distortion.size() == 4);
  REQUIRE(e.groundtruth.empty());

  // Ground truth in the body (IMU) frame, turned into cam0's by T_BS (EuRoC's own cam0 extrinsics).
  const std::string t_bs = "T_BS:\n  cols: 4\n  rows: 4\n  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
                           "         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
                           "        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
                           "         0.0, 0.0, 0.0, 1.0]\n";
  Write(euroc / "mav0" / "cam0" / "sensor.yaml",
        "sensor_type: camera\n" + t_bs + "resolution: [752, 480]\nintrinsics: [458.654, 457.296, 367.215, 248.375]\n"
        "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n");
  const double h = std::sqrt(0.5);  // the body turned 90 degrees about z at the second pose
  Write(euroc / "mav0" / "state_groundtruth_estimate0" / "data.csv",
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v..., b_w..., b_a...\n"
        "1403636579763555584,0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0\n"
        "1403636579813555456,1,0,0," + std::to_string(h) + ",0,0," + std::to_string(h) + ",0,0,0,0,0,0,0,0,0\n");
  const Sequence g = ReadSequence(euroc.string());
  const Trajectory camera = ReadGroundTruth(g);
  REQUIRE(camera.Size() == 2);
  const Eigen::Vector3d lever(-0.0216401454975, -0.064676986768, 0.00981073058949);
  REQUIRE((camera.positions[0] - lever).norm() < 1e-9);
  REQUIRE((camera.positions[1] - (Eigen::Vector3d(1, 0, 0) + Eigen::Vector3d(-lever.y(), lever.x(), lever.z()))).norm() < 1e-6);
  // cam0's optical axis: T_BS's third column, turned with the body (x, y, z -> -y, x, z).
  const Eigen::Vector3d axis = camera.orientations[1] * Eigen::Vector3d::UnitZ();
  REQUIRE((axis - Eigen::Vector3d(-0.025715529948, 0.00414029679422, 0.999660727178)).norm() < 1e-6);
  Write(euroc / "mav0" / "cam0" / "sensor.yaml",
        "T_BS:\n  data: [1, 0, 0, 0,  0, 2, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]\nresolution: [752, 480]\n"
        "intrinsics: [458.654, 457.296, 367.215, 248.375]\ndistortion_coefficients: [0, 0, 0, 0]\n");
  REQUIRE_THAT(ErrorOf([&] { ReadSequence(euroc.string()); }), Catch::Contains("sensor.yaml: T_BS is not a rigid transform"));
}

TEST_CASE("a dataset folder holds sequences, and each says its layout", "[dataset]") {
  const fs::path root = Scratch("dataset");
  fs::copy(TumFolder("rgbd_dataset_freiburg1_a"), root / "rgbd_dataset_freiburg1_a", fs::copy_options::recursive);
  fs::copy(TumFolder("rgbd_dataset_freiburg1_b"), root / "rgbd_dataset_freiburg1_b", fs::copy_options::recursive);
  Write(root / "README", "not a sequence");
  const auto sequences = FindSequences(root.string());
  REQUIRE(sequences.size() == 2);
  REQUIRE(sequences[0].name == "rgbd_dataset_freiburg1_a");
  REQUIRE(LayoutName(sequences[1].layout) == "tum");
  REQUIRE_THAT(ErrorOf([&] { FindSequences(Scratch("empty").string()); }),
               Catch::Contains("no sequence found"));
}
