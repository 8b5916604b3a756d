#include "orbvo/pnp_ransac.h"

#include <opencv2/calib3d.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>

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

Eigen::Isometry3d ExpSe3(const Eigen::Matrix<double, 6, 1>& delta) {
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

// ORB-SLAM2's error of an observation (its g2o edges): (u, v) and, with depth, the virtual right
// camera's u, u - bf / z, against the measured one, ul - bf / depth (EdgeStereoSE3ProjectXYZOnlyPose).
// The third coordinate is thus the disparity's error minus u's, not the disparity's alone as in
// SquaredError. Returns the residual (projection minus observation) in r and its size. As g2o's
// edges, it projects a point behind the camera too.
int OrbSlam2Residual(const PnpCorrespondences& data, const PinholeIntrinsics& camera, size_t i,
                     const Eigen::Vector3d& p, double (&r)[3]) {
  const double inv_z = 1.0 / p.z();
  r[0] = camera.fx * p.x() * inv_z + camera.cx - data.pixel[i].x();
  r[1] = camera.fy * p.y() * inv_z + camera.cy - data.pixel[i].y();
  if (data.disparity[i] < 0) return 2;
  r[2] = r[0] - (data.bf * inv_z - data.disparity[i]);
  return 3;
}

// ORB-SLAM2's chi2 gates, chi-square(2) and chi-square(3) at 95 %; their square roots are its Huber
// deltas.
constexpr double kChi2Mono = 5.991, kChi2Stereo = 7.815;

double ObservationGate(const PnpCorrespondences& data, size_t i) {
  return data.disparity[i] >= 0 ? kChi2Stereo : kChi2Mono;
}

// chi2 of the observation: its error weighted by the information, 1 / scale^2.
double OrbSlam2Chi2(const PnpCorrespondences& data, const PinholeIntrinsics& camera, size_t i,
                    const Eigen::Vector3d& p) {
  double r[3];
  const int n = OrbSlam2Residual(data, camera, i, p, r);
  double e2 = 0;
  for (int k = 0; k < n; ++k) e2 += r[k] * r[k];
  return e2 * data.information[i];
}

// The normal equations of the active observations at `pose`, with ORB-SLAM2's errors and, when
// robust, g2o's Huber kernel (RobustKernelHuber: the information times rho'(chi2)); returns the
// summed cost g2o minimises, rho(chi2) with the kernel, chi2 without (activeRobustChi2). Each
// active observation's chi2 goes to `chi2s` (OrbSlam2Chi2's, the same figures): the edges' errors
// g2o leaves where it last computed them.
double BuildSystem(const PnpCorrespondences& data, const PinholeIntrinsics& camera, const std::vector<uint8_t>& active,
                   bool robust, const Eigen::Isometry3d& pose, NormalEquations& normal, std::vector<double>& chi2s) {
  normal.Clear();
  double cost = 0;
  const Eigen::Matrix3d rotation = pose.linear();
  const Eigen::Vector3d translation = pose.translation();
  for (size_t i = 0; i < data.Size(); ++i) {
    if (!active[i]) continue;
    const Eigen::Vector3d p = rotation * data.world[i] + translation;
    double r[3];
    const int n = OrbSlam2Residual(data, camera, i, p, r);
    double e2 = 0;
    for (int k = 0; k < n; ++k) e2 += r[k] * r[k];
    const double chi2 = e2 * data.information[i];
    chi2s[i] = chi2;
    if (std::abs(p.z()) < 1e-9) continue;
    const double delta2 = ObservationGate(data, i);
    // Within the kernel's delta (most observations) the weight's square root is the
    // correspondence's: no square root on that path.
    double sqrt_weight = data.sqrt_information[i];
    if (robust && chi2 > delta2) {
      const double root = std::sqrt(chi2 * delta2);  // sqrt(chi2) * delta
      sqrt_weight = std::sqrt(data.information[i] * delta2 / root);
      cost += 2 * root - delta2;
    } else {
      cost += chi2;
    }
    const double inv_z = 1.0 / p.z();
    const JacobianRows rows(camera, data.bf, sqrt_weight, p.x() * inv_z, p.y() * inv_z, inv_z, n == 3);
    normal.Add(rows.u, static_cast<float>(sqrt_weight * r[0]));
    normal.Add(rows.v, static_cast<float>(sqrt_weight * r[1]));
    if (n == 3) {  // d(u - bf / z): u's row minus the disparity's
      float right[6];
      for (int c = 0; c < 6; ++c) right[c] = rows.u[c] - rows.disparity[c];
      normal.Add(right, static_cast<float>(sqrt_weight * r[2]));
    }
  }
  return cost;
}

// g2o's OptimizationAlgorithmLevenberg as ORB-SLAM2 runs it (SparseOptimizer::optimize(10)): lambda
// starts at 1e-5 times the largest diagonal entry of H; a step that lowers the cost is taken and
// lambda shrinks, one that does not is undone and lambda doubles, up to 10 tries; the round stops
// after 10 tries without a step, or once three steps in a row lowered the cost by under a
// thousandth (ORB-SLAM2's own stop criterion), or, here, once a step moved the pose by less than
// `tolerance` (PnpOptions::refine_tolerance: a micrometre; g2o's remaining iterations move it by
// less still, and took an eighth of a tracked run's time, orbvo_bench). `evaluated_chi2`: the
// active observations' chi2 at the last pose whose errors were computed, taken or not: g2o leaves
// the edges' errors there, and ORB-SLAM2 classifies its inliers on them.
// A candidate's cost and the system at it are one pass: the system is needed there whenever the
// step is taken, and most are.
void LevenbergMarquardt(const PnpCorrespondences& data, const PinholeIntrinsics& camera,
                        const std::vector<uint8_t>& active, bool robust, int iterations, double tolerance,
                        Eigen::Isometry3d& pose, std::vector<double>& evaluated_chi2) {
  constexpr int kMaxTrials = 10;
  NormalEquations systems[2];  // at the pose, and at the candidate
  int at_pose = 0;
  double cost = BuildSystem(data, camera, active, robust, pose, systems[at_pose], evaluated_chi2);
  double lambda = 1e-5 * systems[at_pose].MaxDiagonal(), ni = 2;
  int small_decreases = 0;
  for (int it = 0; it < iterations; ++it) {
    const double initial_cost = cost;
    const Eigen::Matrix<double, 6, 1> g = systems[at_pose].Gradient();
    double rho = 0, step = -1;  // the step taken, -1 for none
    int trials = 0;
    do {
      const Eigen::Matrix<double, 6, 1> delta = systems[at_pose].SolveDamped(lambda);
      const Eigen::Isometry3d candidate = ExpSe3(delta) * pose;
      double candidate_cost =
          BuildSystem(data, camera, active, robust, candidate, systems[1 - at_pose], evaluated_chi2);
      if (!delta.allFinite()) candidate_cost = std::numeric_limits<double>::max();
      rho = (cost - candidate_cost) / (delta.dot(lambda * delta - g) + 1e-3);
      if (rho > 0 && std::isfinite(candidate_cost)) {
        lambda *= std::max(1.0 / 3.0, std::min(2.0 / 3.0, 1.0 - std::pow(2 * rho - 1, 3)));
        ni = 2;
        cost = candidate_cost;
        pose = candidate;
        step = delta.norm();
        at_pose = 1 - at_pose;
      } else {
        lambda *= ni;
        ni *= 2;
      }
      ++trials;
    } while (rho < 0 && trials < kMaxTrials);
    if (trials == kMaxTrials || rho == 0) return;
    small_decreases = (initial_cost - cost) * 1e3 < initial_cost ? small_decreases + 1 : 0;
    if (small_decreases >= 3 || (step >= 0 && step < tolerance)) return;
  }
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

void OptimizePose(const PnpCorrespondences& data, const PinholeIntrinsics& camera, const PnpOptions& options,
                  PnpResult& result) {
  constexpr int kRounds = 4, kIterations = 10;
  const Eigen::Isometry3d initial = result.world_to_camera;
  result.inlier.assign(data.Size(), 1);
  std::vector<uint8_t> previous_active;
  Eigen::Isometry3d pose = initial;
  std::vector<double> evaluated_chi2(data.Size());
  bool robust = true, previous_robust = true;
  for (int round = 0; round < kRounds; ++round) {
    // Every round starts from the frame's pose; one on the same observations and kernel as the
    // round before ends where it did, so that round's result stands.
    if (round == 0 || robust != previous_robust || result.inlier != previous_active) {
      pose = initial;
      LevenbergMarquardt(data, camera, result.inlier, robust, kIterations, options.refine_tolerance, pose,
                         evaluated_chi2);
    }
    previous_active = result.inlier;
    previous_robust = robust;
    result.world_to_camera = pose;
    result.inliers = 0;
    for (size_t i = 0; i < data.Size(); ++i) {
      // An inlier's error is where g2o last computed it; an outlier's is computed at the pose.
      const double chi2 = previous_active[i] ? evaluated_chi2[i] : OrbSlam2Chi2(data, camera, i, pose * data.world[i]);
      result.inlier[i] = chi2 <= ObservationGate(data, i);
      result.inliers += result.inlier[i];
    }
    if (round == 2) robust = false;  // ORB-SLAM2's last round has no kernel
    if (data.Size() < 10) break;
  }
}

}  // namespace maskfarm
