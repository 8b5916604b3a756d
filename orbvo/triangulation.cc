#include "orbvo/triangulation.h"

#include <Eigen/SVD>

#include <cmath>

namespace maskfarm {

namespace {

// The two rows of the DLT system that the observation `pixel` from `pose` gives.
Eigen::Matrix<double, 2, 4> DltRows(const PinholeIntrinsics& camera, const Eigen::Isometry3d& pose,
                                    const Eigen::Vector2d& pixel) {
  const Eigen::Matrix<double, 3, 4> p = pose.matrix().topRows<3>();
  const double u = (pixel.x() - camera.cx) / camera.fx, v = (pixel.y() - camera.cy) / camera.fy;
  Eigen::Matrix<double, 2, 4> rows;
  rows.row(0) = u * p.row(2) - p.row(0);
  rows.row(1) = v * p.row(2) - p.row(1);
  return rows;
}

}  // namespace

bool Triangulate(const PinholeIntrinsics& camera, const Eigen::Isometry3d& pose_a, const Eigen::Isometry3d& pose_b,
                 const Eigen::Vector2d& pixel_a, const Eigen::Vector2d& pixel_b, Eigen::Vector3d& world) {
  Eigen::Matrix4d a;
  a.topRows<2>() = DltRows(camera, pose_a, pixel_a);
  a.bottomRows<2>() = DltRows(camera, pose_b, pixel_b);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h.w()) < 1e-12) return false;
  world = h.head<3>() / h.w();
  const Eigen::Vector3d in_a = pose_a * world, in_b = pose_b * world;
  if (in_a.z() <= 0 || in_b.z() <= 0) return false;
  if ((camera.Project(in_a) - pixel_a).norm() > 2.0 || (camera.Project(in_b) - pixel_b).norm() > 2.0) {
    return false;
  }
  const Eigen::Vector3d ray_a = world - pose_a.inverse().translation();
  const Eigen::Vector3d ray_b = world - pose_b.inverse().translation();
  const double cos_parallax = ray_a.normalized().dot(ray_b.normalized());
  return cos_parallax < std::cos(0.5 * M_PI / 180.0);
}

}  // namespace maskfarm
