#include "dataset/sequence_reader.h"
#include "evaluation/trajectory_io.h"
#include "synth/renderer.h"
#include "synth/scenarios.h"
#include "test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

using namespace maskfarm;
namespace fs = std::filesystem;

namespace {

synth::Scene SceneOf(const std::string& scenario, const std::string& mode) {
  synth::ScenarioOptions options;
  options.name = scenario;
  options.seed = 1;
  options.mode = ParseSensorMode(mode);
  return synth::BuildScenario(options);
}

// Signed distance from a world point to the surface of an object's box.
double BoxDistance(const synth::SceneObject& object, int frame, const Eigen::Vector3d& world) {
  const Eigen::Vector3d local = object.pose[static_cast<size_t>(frame)].inverse() * world;
  const Eigen::Vector3d q = local.cwiseAbs() - object.half_size;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

double RoomDistance(const synth::Scene& scene, const Eigen::Vector3d& p) {
  return std::min((p - scene.room_min).minCoeff(), (scene.room_max - p).minCoeff());
}

}  // namespace

TEST_CASE("synth writes the documented layout", "[synth]") {
  for (const std::string mode : {"rgbd", "stereo"}) {
    const fs::path dir = SyntheticSequence("static", mode);
    for (const char* file : {"rgb.txt", "groundtruth.txt", "oracle.txt", "calibration.json",
                             "synth.json"}) {
      INFO(dir / file);
      REQUIRE(fs::exists(dir / file));
    }
    REQUIRE(fs::exists(dir / "depth.txt") == (mode == std::string("rgbd")));
    REQUIRE(fs::exists(dir / "right.txt") == (mode == std::string("stereo")));
    const Sequence sequence = ReadSequence(dir.string());
    REQUIRE(sequence.layout == SequenceLayout::kSynthetic);
    REQUIRE(sequence.Frames() == 300);
    REQUIRE(sequence.classes == std::vector<std::string>{"dynamic"});
    REQUIRE(sequence.frames_without_masks == 0);
    REQUIRE(sequence.calibration.width == 640);
    REQUIRE(sequence.calibration.fx == 525.0);
    REQUIRE(SensorModeName(sequence.default_mode) == mode);
    const cv::Mat image = cv::imread(sequence.frames[10].image, cv::IMREAD_UNCHANGED);
    REQUIRE(image.type() == CV_8UC3);
    REQUIRE(image.size() == cv::Size(640, 480));
    if (mode == std::string("rgbd")) {
      REQUIRE(cv::imread(sequence.frames[10].depth, cv::IMREAD_UNCHANGED).type() == CV_16U);
    }
  }
}

TEST_CASE("depth and masks agree with the scene geometry, pixel by pixel", "[synth]") {
  const synth::Scene scene = SceneOf("two-class", "rgbd");
  const Sequence sequence = ReadSequence(SyntheticSequence("two-class", "rgbd"));
  const Trajectory gt = ReadTumTrajectory(sequence.groundtruth);
  const auto& c = sequence.calibration;
  for (int frame : {0, 120, 299}) {
    const cv::Mat depth = cv::imread(sequence.frames[static_cast<size_t>(frame)].depth, cv::IMREAD_UNCHANGED);
    Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
    camera_to_world.linear() = gt.orientations[static_cast<size_t>(frame)].toRotationMatrix();
    camera_to_world.translation() = gt.positions[static_cast<size_t>(frame)];
    REQUIRE((camera_to_world.translation() - scene.camera_pose[static_cast<size_t>(frame)].translation()).norm() < 1e-6);
    std::vector<cv::Mat> masks;
    for (const auto& cls : sequence.classes) {
      masks.push_back(cv::imread(sequence.root + "/masks/" + cls + "/" +
                                     fs::path(sequence.frames[static_cast<size_t>(frame)].image).stem().string() + ".png",
                                 cv::IMREAD_UNCHANGED));
    }
    int checked = 0, masked = 0;
    for (int y = 3; y < c.height; y += 12) {
      for (int x = 3; x < c.width; x += 12) {
        const double z = depth.at<uint16_t>(y, x) / c.depth_factor;
        const Eigen::Vector3d world =
            camera_to_world * Eigen::Vector3d((x - c.cx) / c.fx * z, (y - c.cy) / c.fy * z, z);
        // 16-bit quantisation: 0.1 mm of depth; along a grazing ray a little more.
        const double tolerance = 2e-3 + 1e-4 * z * z;
        for (size_t cls = 0; cls < sequence.classes.size(); ++cls) {
          double on_class = 1e9;
          for (size_t i = 0; i < scene.objects.size(); ++i) {
            const double d = std::abs(BoxDistance(scene.objects[i], frame, world));
            if (scene.objects[i].class_name == sequence.classes[cls]) on_class = std::min(on_class, d);
          }
          const bool in_mask = masks[cls].at<uint8_t>(y, x) != 0;
          INFO("frame " << frame << " pixel " << x << "," << y << " class " << sequence.classes[cls]);
          if (in_mask) {
            REQUIRE(on_class < tolerance);
            ++masked;
          }
        }
        // Every pixel's depth lands on a surface of the scene; an unmasked one on the room or on
        // an object of another class.
        bool on_any = RoomDistance(scene, world) < tolerance;
        for (size_t i = 0; i < scene.objects.size(); ++i) {
          on_any = on_any || std::abs(BoxDistance(scene.objects[i], frame, world)) < tolerance;
        }
        REQUIRE(on_any);
        ++checked;
      }
    }
    REQUIRE(checked > 2000);
    REQUIRE(masked > 300);
  }
}

TEST_CASE("the oracle marks exactly the frames where an object of the class moves", "[synth]") {
  struct Expect {
    const char* scenario;
    const char* cls;
    int blocks;        // contiguous runs of 1s
    bool to_the_end;   // the last frame moves
  };
  for (const Expect& e : {Expect{"inversion", "dynamic", 1, false},
                          Expect{"static-dominant", "dynamic", 0, false},
                          Expect{"late-mover", "dynamic", 1, true},
                          Expect{"late-mover-near", "dynamic", 1, true},
                          Expect{"two-class", "person", 1, false},
                          Expect{"two-class", "car", 0, false}}) {
    const Sequence sequence = ReadSequence(SyntheticSequence(e.scenario, "rgbd"));
    const synth::Scene scene = SceneOf(e.scenario, "rgbd");
    const auto oracle = ReadOracle(sequence);
    const size_t cls = static_cast<size_t>(
        std::find(sequence.classes.begin(), sequence.classes.end(), e.cls) - sequence.classes.begin());
    REQUIRE(cls < sequence.classes.size());
    int blocks = 0;
    for (int f = 0; f < sequence.Frames(); ++f) {
      const bool moving = oracle.At(f, static_cast<int>(cls)) != 0;
      if (moving && (f == 0 || !oracle.At(f - 1, static_cast<int>(cls)))) ++blocks;
      // Cross-check with the object's pose: moving means its pose changes around this frame.
      const auto& pose = std::find_if(scene.objects.begin(), scene.objects.end(),
                                      [&](const auto& o) { return o.class_name == e.cls; })->pose;
      const bool changes =
          (f > 0 && !pose[static_cast<size_t>(f)].isApprox(pose[static_cast<size_t>(f - 1)], 1e-12)) ||
          (f + 1 < sequence.Frames() && !pose[static_cast<size_t>(f)].isApprox(pose[static_cast<size_t>(f + 1)], 1e-12));
      INFO(e.scenario << " " << e.cls << " frame " << f);
      REQUIRE(moving == changes);
    }
    INFO(e.scenario << " " << e.cls);
    REQUIRE(blocks == e.blocks);
    REQUIRE((oracle.At(oracle.frames - 1, static_cast<int>(cls)) != 0) == e.to_the_end);
  }
}

TEST_CASE("scenes are deterministic for a seed and differ between seeds", "[synth]") {
  synth::ScenarioOptions options;
  options.name = "inversion";
  options.seed = 4;
  options.width = 320;
  options.height = 240;
  options.frames = 60;
  const synth::Scene a = synth::BuildScenario(options), b = synth::BuildScenario(options);
  const cv::Mat ia = synth::RenderView(a, 30).image, ib = synth::RenderView(b, 30).image;
  REQUIRE(cv::norm(ia, ib, cv::NORM_INF) == 0);
  options.seed = 5;
  const synth::Scene other = synth::BuildScenario(options);
  REQUIRE(cv::norm(ia, synth::RenderView(other, 30).image, cv::NORM_L1) > 0);
  REQUIRE_FALSE(a.objects[0].half_size.isApprox(other.objects[0].half_size));
}

TEST_CASE("bad synth options are clear errors", "[synth]") {
  synth::ScenarioOptions options;
  options.name = "nonsense";
  REQUIRE_THROWS_WITH(synth::BuildScenario(options), Catch::Contains("unknown scenario 'nonsense'"));
  options.name = "inversion";
  options.frames = 10;
  REQUIRE_THROWS_WITH(synth::BuildScenario(options), Catch::Contains("at least 60 frames"));
}
