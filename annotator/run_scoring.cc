#include "annotator/run_scoring.h"

#include "evaluation/trajectory_evaluation.h"

namespace maskfarm {

ScoringOptions ScoringOptions::For(const Sequence& sequence, SensorMode mode,
                                   std::optional<double> lambda) {
  ScoringOptions options;
  options.alignment = mode == SensorMode::kMono ? AlignmentKind::kSim3 : AlignmentKind::kSe3;
  options.lambda = lambda ? *lambda : DefaultLambda(DatasetKindOf(sequence));
  return options;
}

RunScore ScoreRun(const Sequence& sequence, const Trajectory& groundtruth, const RunResult& run,
                  const ScoringOptions& options) {
  RunScore score;
  score.frames = sequence.Frames();
  score.tracked = run.TrackedFrames();
  score.tracking_rate = score.frames ? static_cast<double>(score.tracked) / score.frames : 0.0;
  EvaluationOptions evaluation;
  evaluation.association = AssociationKind::kTum;
  evaluation.alignment = options.alignment;
  const TrajectoryEvaluation result =
      EvaluateTrajectory(groundtruth, RunTrajectory(sequence, run), evaluation);
  score.alignment_status = AlignmentStatusName(result.alignment.status);
  score.matched = static_cast<int>(result.Matched());
  if (result.ate) score.ate_rmse = result.ate->rmse;
  score.usm = RunUsm(score.tracking_rate, score.ate_rmse, options.lambda);
  return score;
}

}  // namespace maskfarm
