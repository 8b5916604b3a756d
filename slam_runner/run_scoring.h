#pragma once
// Scoring one SLAM run against the sequence's ground truth: ATE RMSE, tracking rate, USM.

#include "dataset/sequence.h"
#include "evaluation/alignment.h"
#include "evaluation/trajectory.h"
#include "slam_runner/slam_backend.h"

#include <optional>
#include <string>

namespace maskfarm {

struct ScoringOptions {
  AlignmentKind alignment = AlignmentKind::kSe3;  // Sim(3) for monocular runs
  double lambda = 10.0;                          // USM, 1/m
  double max_dt = 0.02;                          // pose-to-ground-truth association, s
};

struct RunScore {
  int frames = 0;
  int tracked = 0;
  double tracking_rate = 0.0;
  std::optional<double> ate_rmse;  // absent: nothing tracked, too few pairs, degenerate
  std::optional<double> usm;       // absent when poses exist but their ATE does not
  std::string status;              // the alignment status ("ok", "too_few_pairs", "degenerate")

  // The value the farm ranks runs by: USM, and 0 for a run whose USM is undefined (a SLAM that
  // cannot be aligned to the ground truth has not produced a usable trajectory).
  double Value() const { return usm.value_or(0.0); }
};

// The tracked frames' poses with the frames' stamps.
Trajectory RunTrajectory(const Sequence& sequence, const RunResult& run);

RunScore ScoreRun(const Sequence& sequence, const Trajectory& groundtruth, const RunResult& run,
                  const ScoringOptions& options);

// The sequence's ground truth (duplicate stamps resolved as evaluate_ate.py does). Throws when the
// sequence has none.
Trajectory ReadGroundTruth(const Sequence& sequence);

}  // namespace maskfarm
