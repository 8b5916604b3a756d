#pragma once
// ATE after alignment, and the tracking rate, as evo and TUM's evaluate_ate.py compute them.

#include "evaluation/alignment.h"
#include "evaluation/association.h"
#include "evaluation/trajectory.h"

#include <optional>
#include <vector>

namespace maskfarm {

struct EvaluationOptions {
  AssociationKind association = AssociationKind::kTum;
  double max_dt = -1.0;  // seconds; < 0: DefaultMaxDt(association)
  AlignmentKind alignment = AlignmentKind::kSe3;

  double MaxDt() const { return max_dt < 0 ? DefaultMaxDt(association) : max_dt; }
  void Check() const;  // throws std::invalid_argument
};

// Translation error statistics in metres over the matched pairs.
struct AteStats {
  double rmse = 0, mean = 0, median = 0, max = 0;
};

struct TrajectoryEvaluation {
  Matches matches;
  Alignment alignment;
  std::optional<AteStats> ate;  // absent when nothing matched or the alignment is not defined
  std::vector<double> errors;   // per matched pair, same order as `matches`

  size_t Matched() const { return matches.size(); }
};

// Associates, aligns the estimate onto the reference and measures the translation error. Never
// throws for too few or degenerate pairs: the alignment status says so and `ate` is absent.
// Throws std::invalid_argument for index association of trajectories of different lengths, or
// stamp association with a trajectory that has no stamps.
TrajectoryEvaluation EvaluateTrajectory(const Trajectory& reference, const Trajectory& estimate,
                                        const EvaluationOptions& options);

AteStats ComputeAteStats(std::vector<double> errors);  // errors non-empty

struct TrackingStats {
  size_t frames = 0;   // frames in the sequence
  size_t tracked = 0;  // frames that have a pose
  double Rate() const { return frames == 0 ? 0.0 : static_cast<double>(tracked) / frames; }
};

// A pose counts for the frame it was computed on: estimate stamps are paired one to one with the
// frame stamps (TUM association, |dt| < max_dt). An estimate without stamps (KITTI poses) counts
// pose i for frame i.
TrackingStats CountTrackedFrames(const std::vector<double>& frame_stamps,
                                 const Trajectory& estimate, double max_dt);

}  // namespace maskfarm
