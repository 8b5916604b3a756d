#include "slam_runner/run_scoring.h"

#include "evaluation/trajectory_evaluation.h"
#include "evaluation/trajectory_io.h"
#include "evaluation/usm.h"

#include <stdexcept>

namespace maskfarm {

Trajectory RunTrajectory(const Sequence& sequence, const RunResult& run) {
  Trajectory trajectory;
  for (size_t f = 0; f < run.frames.size(); ++f) {
    if (!run.frames[f].tracked) continue;
    const Eigen::Isometry3d& pose = run.frames[f].camera_to_world;
    trajectory.Add(sequence.frames[f].stamp, pose.translation(), Eigen::Quaterniond(pose.linear()));
  }
  return trajectory;
}

RunScore ScoreRun(const Sequence& sequence, const Trajectory& groundtruth, const RunResult& run,
                  const ScoringOptions& options) {
  RunScore score;
  score.frames = sequence.Frames();
  score.tracked = run.TrackedFrames();
  score.tracking_rate = score.frames ? static_cast<double>(score.tracked) / score.frames : 0.0;
  EvaluationOptions evaluation;
  evaluation.association = AssociationKind::kTum;
  evaluation.max_dt = options.max_dt;
  evaluation.alignment = options.alignment;
  const TrajectoryEvaluation result =
      EvaluateTrajectory(groundtruth, RunTrajectory(sequence, run), evaluation);
  score.status = AlignmentStatusName(result.alignment.status);
  if (result.ate) score.ate_rmse = result.ate->rmse;
  score.usm = RunUsm(score.tracking_rate, score.ate_rmse, options.lambda);
  return score;
}

Trajectory ReadGroundTruth(const Sequence& sequence) {
  if (sequence.groundtruth.empty()) {
    throw std::runtime_error(sequence.root + ": the sequence has no ground truth");
  }
  return ReadTrajectory(sequence.groundtruth, sequence.groundtruth_format,
                        sequence.groundtruth_times, DuplicateStamps::kKeepLast);
}

}  // namespace maskfarm
