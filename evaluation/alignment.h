#pragma once
// Least-squares alignment of estimated positions onto reference positions (Umeyama 1991).

#include <Eigen/Core>

#include <string>
#include <vector>

namespace maskfarm {

enum class AlignmentKind {
  kSe3,   // rotation and translation (Horn / Umeyama without scale): RGB-D, stereo
  kSim3,  // with scale: monocular, whose scale is arbitrary
  kNone,
};

AlignmentKind ParseAlignmentKind(const std::string& name);  // "se3", "sim3", "none"
std::string AlignmentName(AlignmentKind kind);

enum class AlignmentStatus {
  kOk,
  kTooFewPairs,  // fewer than 3 matched pairs
  kDegenerate,   // positions (nearly) collinear or static: the rotation is not determined
};

std::string AlignmentStatusName(AlignmentStatus status);  // "ok", "too_few_pairs", "degenerate"

// p_reference ~ scale * rotation * p_estimate + translation.
struct Alignment {
  AlignmentStatus status = AlignmentStatus::kOk;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  bool Ok() const { return status == AlignmentStatus::kOk; }
  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return scale * rotation * p + translation; }
};

// `estimate[i]` corresponds to `reference[i]`. kNone returns the identity (status kOk for any
// count, kTooFewPairs for none).
Alignment AlignTrajectories(const std::vector<Eigen::Vector3d>& estimate,
                            const std::vector<Eigen::Vector3d>& reference, AlignmentKind kind);

}  // namespace maskfarm
