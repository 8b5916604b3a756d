#include "orbvo/pnp_ransac.h"

#include "orbvo/normal_equations.h"

#include <opencv2/calib3d.hpp>

#include <cmath>

namespace maskfarm {

namespace {

// Squared reprojection error, with the disparity term for observations that have depth.
double SquaredError(const PnpCorrespondences& data, const PinholeIntrinsics& camera, size_t i,
                    const Eigen::Vector3d& p) {
  double e2 = (camera.Project(p) - data.pixel[i]).squaredNorm();
  if (data.disparity[i] >= 0) {
    const double d = data.bf / p.z() - data.disparity[i];
    e2 += d * d;
  }
  return e2;
}

// Without flags, counting stops once even every remaining observation could not bring the count
// above `to_beat` (a RANSAC hypothesis that cannot win; most of P3P's up to four solutions).
int CountInliers(const PnpCorrespondences& data, const PinholeIntrinsics& camera,
                 const Eigen::Isometry3d& pose, double threshold2, std::vector<uint8_t>* flags, int to_beat = -1) {
  int count = 0;
  if (flags) flags->assign(data.Size(), 0);
  const int n = static_cast<int>(data.Size());
  for (size_t i = 0; i < data.Size(); ++i) {
    if (!flags && count + (n - static_cast<int>(i)) <= to_beat) return count;
    const Eigen::Vector3d p = pose * data.world[i];
    if (p.z() <= 1e-6) continue;
    // chi-square(3)/chi-square(2) = 7.81/5.99: the extra coordinate gets a proportionally larger gate.
    const double gate = data.disparity[i] >= 0 ? threshold2 * 1.304 : threshold2;
    if (SquaredError(data, camera, i, p) < gate * data.scale2[i]) {
      ++count;
      if (flags) (*flags)[i] = 1;
    }
  }
  return count;
}

// The pose of a rotation vector and a translation (solveP3P's), through Eigen's angle-axis rather
// than cv::Rodrigues, whose matrices cost more than the conversion (a P3P sample gives up to four).
Eigen::Isometry3d FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  const Eigen::Vector3d r(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const double angle = r.norm();
  if (angle > 0) pose.linear() = Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return pose;
}

// One observation of the point p (camera frame) in the normal equations, with its Huber weight.
void AddObservation(const PnpCorrespondences& data, const PinholeIntrinsics& camera, size_t i,
                    const Eigen::Vector3d& p, double huber, NormalEquations& normal) {
  const double inv_z = 1.0 / p.z();
  const double x = p.x() * inv_z, y = p.y() * inv_z;
  const double eu = camera.fx * x + camera.cx - data.pixel[i].x();
  const double ev = camera.fy * y + camera.cy - data.pixel[i].y();
  const bool stereo = data.disparity[i] >= 0;
  const double ed = stereo ? data.bf * inv_z - data.disparity[i] : 0.0;
  const double info = data.information[i];
  // Within the Huber threshold (most observations) the weight is the information, whose square
  // root is the correspondence's: no square root here, whose latency stalled the loop.
  const double norm2 = (eu * eu + ev * ev + ed * ed) * info;
  double sqrt_weight = data.sqrt_information[i];
  if (norm2 > huber * huber) {
    const double norm = std::sqrt(norm2);
    if (norm > huber) sqrt_weight = std::sqrt(info * (huber / norm));
  }
  const JacobianRows rows(camera, data.bf, sqrt_weight, x, y, inv_z, stereo);
  normal.Add(rows.u, static_cast<float>(sqrt_weight * eu));
  normal.Add(rows.v, static_cast<float>(sqrt_weight * ev));
  if (stereo) normal.Add(rows.disparity, static_cast<float>(sqrt_weight * ed));
}

}  // namespace

Eigen::Isometry3d PoseFromRotationTranslation(const cv::Mat& r, const cv::Mat& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) pose.linear()(i, j) = r.at<double>(i, j);
    pose.translation()(i) = t.at<double>(i);
  }
  return pose;
}

PnpResult SolvePnpRansac(const PnpCorrespondences& data, const PinholeIntrinsics& camera,
                         const PnpOptions& options, cv::RNG& rng) {
  PnpResult best;
  const int n = static_cast<int>(data.Size());
  if (n < 4) return best;
  const double threshold2 = options.threshold_px * options.threshold_px;
  const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  int iterations = options.max_iterations;
  std::vector<cv::Point3d> object(3);
  std::vector<cv::Point2d> image(3);
  std::vector<cv::Mat> rvecs, tvecs;
  for (int it = 0; it < iterations; ++it) {
    int sample[3];
    for (int k = 0; k < 3; ++k) {
      bool fresh;
      do {
        sample[k] = rng.uniform(0, n);
        fresh = true;
        for (int j = 0; j < k; ++j) fresh = fresh && sample[j] != sample[k];
      } while (!fresh);
      const auto& w = data.world[static_cast<size_t>(sample[k])];
      const auto& p = data.pixel[static_cast<size_t>(sample[k])];
      object[static_cast<size_t>(k)] = {w.x(), w.y(), w.z()};
      image[static_cast<size_t>(k)] = {p.x(), p.y()};
    }
    int solutions = 0;
    try {
      solutions = cv::solveP3P(object, image, K, cv::noArray(), rvecs, tvecs, cv::SOLVEPNP_P3P);
    } catch (const cv::Exception&) {
      continue;  // a degenerate sample (collinear points)
    }
    for (int s = 0; s < solutions; ++s) {
      const Eigen::Isometry3d pose = FromRvecTvec(rvecs[static_cast<size_t>(s)],
                                                  tvecs[static_cast<size_t>(s)]);
      if (!pose.matrix().allFinite()) continue;
      const int inliers = CountInliers(data, camera, pose, threshold2, nullptr, best.inliers);
      if (inliers > best.inliers) {
        best.inliers = inliers;
        best.world_to_camera = pose;
        const double ratio = static_cast<double>(inliers) / n;
        const double all_inlier = std::pow(ratio, 3);
        if (all_inlier > 0.999999) {
          iterations = it + 1;
        } else if (all_inlier > 1e-9) {
          const double needed = std::log(1 - options.confidence) / std::log(1 - all_inlier);
          iterations = std::min(iterations, std::max(it + 1, static_cast<int>(std::ceil(needed))));
        }
      }
    }
  }
  if (best.inliers < 4) return best;
  best.inliers = CountInliers(data, camera, best.world_to_camera, threshold2, &best.inlier);
  RefinePose(data, camera, options, best);
  best.ok = true;
  return best;
}

void RefinePose(const PnpCorrespondences& data, const PinholeIntrinsics& camera,
                const PnpOptions& options, PnpResult& result) {
  const double threshold2 = options.threshold_px * options.threshold_px;
  const double huber = std::sqrt(threshold2);
  NormalEquations normal;
  for (int round = 0; round < 2; ++round) {
    for (int it = 0; it < options.refine_iterations; ++it) {
      normal.Clear();
      const Eigen::Matrix3d rotation = result.world_to_camera.linear();
      const Eigen::Vector3d translation = result.world_to_camera.translation();
      for (size_t i = 0; i < data.Size(); ++i) {
        if (!result.inlier[i]) continue;
        const Eigen::Vector3d p = rotation * data.world[i] + translation;
        if (p.z() <= 1e-6) continue;
        AddObservation(data, camera, i, p, huber, normal);
      }
      const Eigen::Matrix<double, 6, 1> delta = normal.Solve();
      if (!delta.allFinite()) return;
      result.world_to_camera = ExpSe3(delta) * result.world_to_camera;
      if (delta.norm() < options.refine_tolerance) break;
    }
    result.inliers = CountInliers(data, camera, result.world_to_camera, threshold2, &result.inlier);
  }
}

}  // namespace maskfarm
