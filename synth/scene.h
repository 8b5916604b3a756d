#pragma once
// A synthetic dynamic scene: a textured room, textured boxes that may move, and a camera path,
// all given per frame so that rendering frame k needs nothing but the scene.

#include "core/sensor_mode.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace maskfarm::synth {

// Pinhole camera; x right, y down, z forward. The stereo right camera sits `baseline` metres
// along the left camera's +x axis, rectified (same intrinsics and orientation).
struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  double baseline = 0.1;
  // The right camera's pose in the left's when it is not the ideal rectified one (EuRoC layout).
  std::optional<Eigen::Isometry3d> right_in_left;
};

struct TexturedSurface {
  int texture = 0;       // index into Scene::textures
  double texel = 0.004;  // metres per texel
  double shade = 1.0;    // brightness factor of this face
};

// An axis-aligned box in its own frame, posed per frame in the world.
struct SceneObject {
  std::string class_name;
  Eigen::Vector3d half_size = Eigen::Vector3d::Ones();
  TexturedSurface surface;
  std::vector<Eigen::Isometry3d> pose;  // object-to-world, one per frame
};

struct Scene {
  std::string name;
  SensorMode mode = SensorMode::kRgbd;
  PinholeCamera camera;
  double fps = 30.0;
  // The room is the inside of the box [room_min, room_max]; faces in the order -x, +x, -y, +y,
  // -z, +z.
  Eigen::Vector3d room_min{-4, -1.5, -2}, room_max{4, 1.5, 6};
  TexturedSurface room_faces[6];
  std::vector<cv::Mat> textures;             // CV_8UC3, square, tiling
  std::vector<SceneObject> objects;
  std::vector<Eigen::Isometry3d> camera_pose;  // camera-to-world, one per frame
  std::vector<std::string> classes;           // sorted; objects' classes
  uint64_t seed = 0;
  double noise_sigma = 1.5;  // image noise, grey levels

  int Frames() const { return static_cast<int>(camera_pose.size()); }
  double Stamp(int frame) const { return 1.0 + frame / fps; }
  // 1 when an object of class `cls` moves at `frame` (its pose differs from the previous or the
  // next frame's).
  bool ClassMoving(const std::string& cls, int frame) const;
};

}  // namespace maskfarm::synth
