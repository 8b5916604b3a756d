#pragma once
// A rendered scene written as an EuRoC MAV sequence, with what makes real EuRoC data hard and
// what the farm must undo: lens distortion (radial-tangential, in each cam's sensor.yaml), an
// unrectified pair (cam1 slightly turned and offset from the ideal stereo position, its pose in
// T_BS), ground truth of the body (IMU) frame, not the camera's, and optionally motion blur and
// exposure changes on top of the renderer's sensor noise. The truth of all of it is in the files,
// so rectification, T_BS and monocular initialisation are tested against known values.

#include "synth/scene.h"

#include <Eigen/Geometry>

#include <filesystem>

namespace maskfarm::synth {

struct EurocOptions {
  double k1 = -0.12, k2 = 0.03, p1 = 0.0004, p2 = -0.0003;  // both cameras
  // cam1 in cam0's frame: along cam0's x by the scene's baseline, then off the ideal pose.
  double right_yaw_deg = 0.4, right_pitch_deg = -0.25;
  Eigen::Vector3d right_offset{0.0, 0.0015, -0.001};
  bool degrade = false;  // motion blur (half the frame time's image motion) and exposure changes

  Eigen::Isometry3d RightInLeft(double baseline) const;
  // cam0's pose in the body frame: EuRoC's own cam0 extrinsics (camera z along the body's x).
  static Eigen::Isometry3d LeftInBody();
};

// Writes `scene` (any mode: the EuRoC layout is always a grey stereo pair) into `staging`:
// mav0/cam0, mav0/cam1, mav0/state_groundtruth_estimate0, masks/<class>/<stamp ns>.png (cam0's),
// oracle.txt. Throws std::runtime_error naming a file that cannot be written.
void WriteEurocStaging(const Scene& scene, const std::filesystem::path& staging, const EurocOptions& options);

}  // namespace maskfarm::synth
