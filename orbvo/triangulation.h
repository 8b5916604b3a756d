#pragma once
// Linear triangulation of one point from two views (ORB-SLAM2's Initializer::Triangulate, the DLT
// by SVD, with the checks of its CheckRT and of LocalMapping::CreateNewMapPoints: in front of both
// cameras, reprojection error, parallax). Departs: fixed bounds (2 pixels, 0.5 degrees) where
// ORB-SLAM2 scales the error bound with the pyramid level and asks 1 degree at initialisation.

#include "orbvo/camera.h"

#include <Eigen/Geometry>

namespace maskfarm {

// The point seen at `pixel_a` from world-to-camera pose `pose_a` and at `pixel_b` from `pose_b`;
// false unless it lies in front of both cameras, reprojects within 2 pixels in each and is seen
// with more than 0.5 degrees of parallax.
bool Triangulate(const PinholeIntrinsics& camera, const Eigen::Isometry3d& pose_a, const Eigen::Isometry3d& pose_b,
                 const Eigen::Vector2d& pixel_a, const Eigen::Vector2d& pixel_b, Eigen::Vector3d& world);

}  // namespace maskfarm
