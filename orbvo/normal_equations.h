#pragma once
// The linear system of a camera pose update, shared by orbvo's refinement (pnp_ransac.cc) and
// ORB-SLAM2's PoseOptimization (pose_optimization.cc): the update's rows per observation, their
// sums, and the update applied. Internal to orbvo.

#include "orbvo/camera.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace maskfarm {

// The pose of an update delta = (translation, rotation vector), applied on the left.
inline Eigen::Isometry3d ExpSe3(const Eigen::Matrix<double, 6, 1>& delta) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d phi = delta.tail<3>();
  const double angle = phi.norm();
  if (angle > 1e-12) t.linear() = Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
  t.translation() = delta.head<3>();
  return t;
}

// The Gauss-Newton system of a pose update delta = (translation, rotation), applied on the left,
// from the rows of the weighted Jacobian A (each row times the square root of its weight) and the
// weighted errors b: H = A^T A and g = A^T b as dot products over the columns of blocks of rows
// small enough to stay in the first-level cache, several times faster than summing an outer
// product per observation.
class NormalEquations {
 public:
  void Clear() {
    rows_ = 0;
    h_.setZero();
    g_.setZero();
  }
  // A row of A (already weighted) and its weighted error.
  void Add(const float (&j)[6], float error) {
    for (int c = 0; c < 6; ++c) block_(rows_, c) = j[c];
    block_(rows_, 6) = error;
    if (++rows_ == kBlock) Reduce();
  }
  Eigen::Matrix<double, 6, 1> Solve() { return SolveDamped(1e-6); }
  // The step of (H + lambda I) delta = -g (Levenberg-Marquardt's, g2o's setLambda).
  Eigen::Matrix<double, 6, 1> SolveDamped(double lambda) {
    Reduce();
    Eigen::Matrix<double, 6, 6> h = h_.selfadjointView<Eigen::Upper>();
    h.diagonal().array() += lambda;
    return -h.ldlt().solve(g_);
  }
  double MaxDiagonal() {
    Reduce();
    return h_.diagonal().maxCoeff();
  }
  const Eigen::Matrix<double, 6, 1>& Gradient() {
    Reduce();
    return g_;
  }

 private:
  static constexpr Eigen::Index kBlock = 256;  // 7 kB of rows

  void Reduce() {
    for (int r = 0; r < 6; ++r) {
      const auto column = block_.col(r).head(rows_);
      for (int c = r; c < 6; ++c) h_(r, c) += column.dot(block_.col(c).head(rows_));
      g_(r) += column.dot(block_.col(6).head(rows_));
    }
    rows_ = 0;
  }

  // The rows of A, then b, column-major, in single precision: a block's sums take half the
  // vector operations, and the step only steers the iteration, whose errors and Jacobian are
  // evaluated in double (its fixed point, g = 0, moves by far less than a micrometre).
  Eigen::Matrix<float, kBlock, 7> block_;
  Eigen::Index rows_ = 0;
  Eigen::Matrix<double, 6, 6> h_ = Eigen::Matrix<double, 6, 6>::Zero();  // upper triangle
  Eigen::Matrix<double, 6, 1> g_ = Eigen::Matrix<double, 6, 1>::Zero();
};

// The rows d(u, v, disparity)/d(delta) of p' = p + t + phi x p for the point at normalised
// coordinates (x, y) and inverse depth inv_z, times the square root of its weight, in single
// precision (the normal equations' blocks), written out: the product of the projection's 3x3
// Jacobian with [I, -[p]x], whose zeros cost most of the time.
struct JacobianRows {
  float u[6], v[6], disparity[6];
  JacobianRows(const PinholeIntrinsics& camera, double bf, double sqrt_weight, double x, double y, double inv_z,
               bool stereo) {
    const float fx = static_cast<float>(camera.fx * sqrt_weight), fy = static_cast<float>(camera.fy * sqrt_weight);
    const float xf = static_cast<float>(x), yf = static_cast<float>(y), izf = static_cast<float>(inv_z);
    u[0] = fx * izf, u[1] = 0.0f, u[2] = -fx * xf * izf, u[3] = -fx * xf * yf, u[4] = fx * (1.0f + xf * xf);
    u[5] = -fx * yf;
    v[0] = 0.0f, v[1] = fy * izf, v[2] = -fy * yf * izf, v[3] = -fy * (1.0f + yf * yf), v[4] = fy * xf * yf;
    v[5] = fy * xf;
    if (!stereo) return;
    const float bff = static_cast<float>(bf * sqrt_weight);
    disparity[0] = disparity[1] = disparity[5] = 0.0f;
    disparity[2] = -bff * izf * izf, disparity[3] = -bff * yf * izf, disparity[4] = bff * xf * izf;
  }
};

}  // namespace maskfarm
