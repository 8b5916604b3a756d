#include "evaluation/trajectory_evaluation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace maskfarm {

void EvaluationOptions::Check() const {
  if (!(MaxDt() > 0) || !std::isfinite(MaxDt())) {
    throw std::invalid_argument("max_dt must be a positive number of seconds");
  }
}

namespace {

Matches Associate(const Trajectory& reference, const Trajectory& estimate,
                  const EvaluationOptions& options) {
  if (options.association == AssociationKind::kIndex) {
    return AssociateByIndex(reference.Size(), estimate.Size());
  }
  if (!reference.has_stamps || !estimate.has_stamps) {
    throw std::invalid_argument("association by timestamp needs stamps on both trajectories "
                                "(give a times file for KITTI poses, or associate by index)");
  }
  if (options.association == AssociationKind::kTum) {
    return AssociateTum(reference.stamps, estimate.stamps, options.MaxDt());
  }
  return AssociateNearest(reference.stamps, estimate.stamps, options.MaxDt());
}

}  // namespace

AteStats ComputeAteStats(std::vector<double> errors) {
  AteStats stats;
  const auto n = static_cast<double>(errors.size());
  double squares = 0.0, sum = 0.0;
  for (double e : errors) {
    squares += e * e;
    sum += e;
  }
  stats.rmse = std::sqrt(squares / n);
  stats.mean = sum / n;
  stats.max = *std::max_element(errors.begin(), errors.end());
  // numpy's median: the mean of the two middle values for an even count.
  const size_t mid = errors.size() / 2;
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(mid), errors.end());
  stats.median = errors[mid];
  if (errors.size() % 2 == 0) {
    const double lower = *std::max_element(errors.begin(),
                                           errors.begin() + static_cast<std::ptrdiff_t>(mid));
    stats.median = 0.5 * (lower + stats.median);
  }
  return stats;
}

TrajectoryEvaluation EvaluateTrajectory(const Trajectory& reference, const Trajectory& estimate,
                                        const EvaluationOptions& options) {
  options.Check();
  TrajectoryEvaluation result;
  if (estimate.Empty()) {  // nothing tracked: nothing to associate, whatever the method
    result.alignment.status = AlignmentStatus::kTooFewPairs;
    return result;
  }
  result.matches = Associate(reference, estimate, options);
  std::vector<Eigen::Vector3d> est, ref;
  est.reserve(result.matches.size());
  ref.reserve(result.matches.size());
  for (auto [r, e] : result.matches) {
    ref.push_back(reference.positions[r]);
    est.push_back(estimate.positions[e]);
  }
  result.alignment = AlignTrajectories(est, ref, options.alignment);
  if (!result.alignment.Ok()) return result;
  for (size_t i = 0; i < est.size(); ++i) {
    result.errors.push_back((result.alignment.Apply(est[i]) - ref[i]).norm());
  }
  result.ate = ComputeAteStats(result.errors);
  return result;
}

TrackingStats CountTrackedFrames(const std::vector<double>& frame_stamps,
                                 const Trajectory& estimate, double max_dt) {
  TrackingStats stats;
  stats.frames = frame_stamps.size();
  if (!estimate.has_stamps) {
    stats.tracked = std::min(estimate.Size(), frame_stamps.size());
  } else {
    stats.tracked = AssociateTum(frame_stamps, estimate.stamps, max_dt).size();
  }
  return stats;
}

}  // namespace maskfarm
