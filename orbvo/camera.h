#pragma once
// The camera a run sees through, fixed for the run: the pinhole, the image bounds, the stereo
// baseline term bf, ORB-SLAM2's ThDepth and the pyramid's scales. ORB-SLAM2 keeps the same as
// static members of Frame (fx, fy, cx, cy, mbf, mThDepth, mnMinX/mnMaxX, mvLevelSigma2) and the
// projections in Frame::isInFrustum and Frame::UnprojectStereo. Departs: a virtual 8 cm baseline
// for RGB-D, as ORB-SLAM2's Kinect settings give bf.

#include <Eigen/Geometry>

#include <optional>

namespace maskfarm {

class FeatureCache;
struct Calibration;

struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Vector2d Project(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
};

struct CameraModel {
  PinholeIntrinsics pinhole;
  int width = 0, height = 0;
  double bf = 0.0;              // fx * baseline: a real stereo rig's, or a virtual 8 cm for RGB-D
  double close_depth = 0.0;     // metres: ORB-SLAM2's ThDepth (infinite without th_depth)
  double scale2[16] = {};       // per pyramid level: (scale factor^level)^2, ORB-SLAM2's mvLevelSigma2
  double scale[16] = {};        // per pyramid level: sqrt(scale2), a search window's factor
  double information[16] = {};       // per pyramid level: 1 / scale2, a squared error's weight
  double sqrt_information[16] = {};  // per pyramid level: sqrt(information), a Jacobian row's

  // th_depth: in baselines, as ORB-SLAM2's settings give ThDepth; 0 for none.
  static CameraModel Of(const Calibration& calibration, const FeatureCache& cache, double th_depth);

  // A point in camera coordinates from its pixel and depth.
  Eigen::Vector3d Unproject(double x, double y, double z) const {
    return {(x - pinhole.cx) / pinhole.fx * z, (y - pinhole.cy) / pinhole.fy * z, z};
  }
  // Where a world point falls in the image from `world_to_camera`, if in front of the camera and
  // inside the image (ORB-SLAM2's Frame::isInFrustum, without its viewing-angle test).
  std::optional<Eigen::Vector2d> ProjectIntoImage(const Eigen::Isometry3d& world_to_camera,
                                                  const Eigen::Vector3d& world) const {
    // Inline: every search projects the whole local map, thousands of points a frame.
    const Eigen::Vector3d p = world_to_camera.linear() * world + world_to_camera.translation();
    if (p.z() < 0.05) return std::nullopt;
    const Eigen::Vector2d uv = pinhole.Project(p);
    if (uv.x() < 0 || uv.y() < 0 || uv.x() >= width || uv.y() >= height) return std::nullopt;
    return uv;
  }
  // ORB-SLAM2's 95 % reprojection bound at a pyramid level (chi-square, 2 degrees of freedom).
  double ReprojectionBound2(int octave) const { return 5.991 * scale2[octave]; }
};

}  // namespace maskfarm
