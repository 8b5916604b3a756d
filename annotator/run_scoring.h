#pragma once
// The farm's scoring of one SLAM run against the sequence's ground truth: ATE RMSE, tracking rate,
// USM, and the value runs are ranked by. Policy of the farm, not of any SLAM.

#include "dataset/sequence.h"
#include "evaluation/alignment.h"
#include "evaluation/trajectory.h"
#include "evaluation/usm.h"
#include "slam_runner/slam_backend.h"

#include <optional>
#include <string>

namespace maskfarm {

struct ScoringOptions {
  AlignmentKind alignment = AlignmentKind::kSe3;        // Sim(3) for monocular runs
  double lambda = DefaultLambda(DatasetKind::kIndoor);  // USM, 1/m

  // The paper's choice for a sequence run in `mode`: Sim(3) for monocular, lambda as given or
  // the default of the sequence's kind (KITTI or indoor).
  static ScoringOptions For(const Sequence& sequence, SensorMode mode,
                            std::optional<double> lambda = std::nullopt);
};

struct RunScore {
  int frames = 0;
  int tracked = 0;
  double tracking_rate = 0.0;
  std::optional<double> ate_rmse;  // absent: nothing tracked, too few pairs, degenerate
  std::optional<double> usm;       // absent when poses exist but their ATE does not
  std::string alignment_status;    // "ok", "too_few_pairs", "degenerate"
  int matched = 0;                 // poses associated with a ground-truth stamp

  // The value the farm ranks runs by: USM, and 0 for a run whose USM is undefined (a SLAM that
  // cannot be aligned to the ground truth has not produced a usable trajectory).
  double Value() const { return usm.value_or(0.0); }
};

// Associates as TUM's evaluate_ate.py does (its default window).
RunScore ScoreRun(const Sequence& sequence, const Trajectory& groundtruth, const RunResult& run,
                  const ScoringOptions& options);

}  // namespace maskfarm
