#pragma once
// An unrectified stereo pair (EuRoC) made into what a stereo SLAM reads: both cameras rectified
// with OpenCV's stereoRectify (zero disparity at infinity, no black border), the images and the
// semantic masks (nearest neighbour, so classes stay classes) warped with the same maps, once per
// sequence, into a folder of their own.

#include "dataset/sequence.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <string>

namespace maskfarm {

struct StereoRectification {
  Calibration calibration;  // of the rectified left camera: no distortion, `baseline` set
  cv::Mat left_x, left_y, right_x, right_y;  // remap maps, CV_32F
  // The rectified left camera's pose in the raw left camera's frame (a rotation only).
  Eigen::Isometry3d rectified_in_left = Eigen::Isometry3d::Identity();
};

// Throws std::runtime_error when the rig cannot be rectified (no baseline, different sizes).
StereoRectification ComputeRectification(const StereoRig& rig);

// The sequence as a rectified stereo sequence: frames, right images and masks read from `folder`
// (written there unless a complete copy is already there), the rectified calibration, the ground
// truth turned onto the rectified camera, default mode stereo. A sequence without a rig comes back
// as it is. The copy is made whole, then marked complete, so a killed job leaves none half-made.
Sequence RectifyStereo(const Sequence& raw, const std::string& folder);

}  // namespace maskfarm
