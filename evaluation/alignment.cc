#include "evaluation/alignment.h"

#include "core/enum_names.h"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <stdexcept>

namespace maskfarm {

namespace {

constexpr EnumName<AlignmentKind> kAlignmentNames[] = {
    {AlignmentKind::kSe3, "se3"},
    {AlignmentKind::kSim3, "sim3"},
    {AlignmentKind::kNone, "none"}};

constexpr EnumName<AlignmentStatus> kStatusNames[] = {
    {AlignmentStatus::kOk, "ok"},
    {AlignmentStatus::kTooFewPairs, "too_few_pairs"},
    {AlignmentStatus::kDegenerate, "degenerate"}};

}  // namespace

AlignmentKind ParseAlignmentKind(const std::string& name) {
  return ParseName(kAlignmentNames, name, "alignment");
}

std::string AlignmentName(AlignmentKind kind) { return NameOf(kAlignmentNames, kind); }

std::string AlignmentStatusName(AlignmentStatus status) { return NameOf(kStatusNames, status); }

Alignment AlignTrajectories(const std::vector<Eigen::Vector3d>& estimate,
                            const std::vector<Eigen::Vector3d>& reference, AlignmentKind kind) {
  if (estimate.size() != reference.size()) {
    throw std::invalid_argument("alignment needs as many estimated as reference positions");
  }
  Alignment alignment;
  const size_t n = estimate.size();
  if (kind == AlignmentKind::kNone) {
    if (n == 0) alignment.status = AlignmentStatus::kTooFewPairs;
    return alignment;
  }
  if (n < 3) {
    alignment.status = AlignmentStatus::kTooFewPairs;
    return alignment;
  }
  Eigen::Vector3d mean_est = Eigen::Vector3d::Zero(), mean_ref = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mean_est += estimate[i];
    mean_ref += reference[i];
  }
  mean_est /= static_cast<double>(n);
  mean_ref /= static_cast<double>(n);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double variance_est = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d e = estimate[i] - mean_est;
    covariance += (reference[i] - mean_ref) * e.transpose();
    variance_est += e.squaredNorm();
  }
  covariance /= static_cast<double>(n);
  variance_est /= static_cast<double>(n);

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  // Rank < 2: a static camera, or one of the two point sets on a line, leaves a rotation about
  // that line (or any rotation) equally good; the alignment, and so the ATE, is not defined.
  if (!(d(0) > 0.0) || d(1) <= 1e-10 * d(0)) {
    alignment.status = AlignmentStatus::kDegenerate;
    return alignment;
  }
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2, 2) = -1;
  alignment.rotation = svd.matrixU() * s * svd.matrixV().transpose();
  if (kind == AlignmentKind::kSim3) {
    alignment.scale = (d.asDiagonal() * s).trace() / variance_est;
  }
  alignment.translation = mean_ref - alignment.scale * alignment.rotation * mean_est;
  return alignment;
}

}  // namespace maskfarm
