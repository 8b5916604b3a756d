#include "orbvo/pose_optimization.h"

#include "orbvo/normal_equations.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace maskfarm {

namespace {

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

// chi2 of a residual of n coordinates: its squared norm weighted by the information, 1 / scale^2.
double Chi2(const double (&r)[3], int n, double information) {
  double e2 = 0;
  for (int k = 0; k < n; ++k) e2 += r[k] * r[k];
  return e2 * information;
}

double OrbSlam2Chi2(const PnpCorrespondences& data, const PinholeIntrinsics& camera, size_t i,
                    const Eigen::Vector3d& p) {
  double r[3];
  const int n = OrbSlam2Residual(data, camera, i, p, r);
  return Chi2(r, n, data.information[i]);
}

// The normal equations of the active observations at `pose`, with ORB-SLAM2's errors and, when
// robust, g2o's Huber kernel (RobustKernelHuber: the information times rho'(chi2)); returns the
// summed cost g2o minimises, rho(chi2) with the kernel, chi2 without (activeRobustChi2). Each
// active observation's chi2 goes to `chi2s`: the edges' errors g2o leaves where it last computed
// them. `kernel_engaged` is set when the kernel changed an observation's weight.
double BuildSystem(const PnpCorrespondences& data, const PinholeIntrinsics& camera, const std::vector<uint8_t>& active,
                   bool robust, const Eigen::Isometry3d& pose, NormalEquations& normal, std::vector<double>& chi2s,
                   bool& kernel_engaged) {
  normal.Clear();
  double cost = 0;
  const Eigen::Matrix3d rotation = pose.linear();
  const Eigen::Vector3d translation = pose.translation();
  for (size_t i = 0; i < data.Size(); ++i) {
    if (!active[i]) continue;
    const Eigen::Vector3d p = rotation * data.world[i] + translation;
    double r[3];
    const int n = OrbSlam2Residual(data, camera, i, p, r);
    const double chi2 = Chi2(r, n, data.information[i]);
    chi2s[i] = chi2;
    if (std::abs(p.z()) < 1e-9) continue;
    const double delta2 = ObservationGate(data, i);
    // Within the kernel's delta (most observations) the weight's square root is the
    // correspondence's: no square root on that path.
    double sqrt_weight = data.sqrt_information[i];
    if (robust && chi2 > delta2) {
      kernel_engaged = true;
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
// the edges' errors there, and ORB-SLAM2 classifies its inliers on them. Returns whether the
// kernel changed a weight anywhere: if not, the run without it is this one.
// A candidate's cost and the system at it are one pass: the system is needed there whenever the
// step is taken, and most are.
bool LevenbergMarquardt(const PnpCorrespondences& data, const PinholeIntrinsics& camera,
                        const std::vector<uint8_t>& active, bool robust, int iterations, double tolerance,
                        Eigen::Isometry3d& pose, std::vector<double>& evaluated_chi2) {
  constexpr int kMaxTrials = 10;
  bool kernel_engaged = false;
  NormalEquations systems[2];  // at the pose, and at the candidate
  int at_pose = 0;
  double cost = BuildSystem(data, camera, active, robust, pose, systems[at_pose], evaluated_chi2, kernel_engaged);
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
          BuildSystem(data, camera, active, robust, candidate, systems[1 - at_pose], evaluated_chi2, kernel_engaged);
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
    if (trials == kMaxTrials || rho == 0) break;
    small_decreases = (initial_cost - cost) * 1e3 < initial_cost ? small_decreases + 1 : 0;
    if (small_decreases >= 3 || (step >= 0 && step < tolerance)) break;
  }
  return kernel_engaged;
}

}  // namespace

void OptimizePose(const PnpCorrespondences& data, const PinholeIntrinsics& camera, const PnpOptions& options,
                  PnpResult& result) {
  constexpr int kRounds = 4, kIterations = 10;
  const Eigen::Isometry3d initial = result.world_to_camera;
  result.inlier.assign(data.Size(), 1);
  std::vector<uint8_t> previous_active;
  Eigen::Isometry3d pose = initial;
  std::vector<double> evaluated_chi2(data.Size());
  bool robust = true, previous_robust = true, kernel_engaged = true;
  for (int round = 0; round < kRounds; ++round) {
    // Every round starts from the frame's pose; one on the same observations as the round before,
    // with the same kernel or one that changed no weight there, ends where it did, so that
    // round's result stands.
    const bool same_run = result.inlier == previous_active && (robust == previous_robust || !kernel_engaged);
    if (round == 0 || !same_run) {
      pose = initial;
      kernel_engaged = LevenbergMarquardt(data, camera, result.inlier, robust, kIterations, options.refine_tolerance,
                                          pose, evaluated_chi2);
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
