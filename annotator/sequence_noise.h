#pragma once
// How far apart two masks' scores must be to count as different, for one sequence: the config's
// σ_a and σ_r ("noise": "fixed"), or σ_a raised to what the sequence's own sample runs show
// ("noise": "runs"; docs/method.md). A pure function of the config and the recorded runs, so
// every stage, shard and resume sees the same.

#include "aggregator/aggregation_options.h"
#include "annotator/farm_config.h"
#include "annotator/sequence_state.h"
#include "db/database.h"

#include <vector>

namespace maskfarm {

struct MeasuredNoise {
  double run_spread = 0.0;  // median over the samples of the standard deviation of their runs
  int samples = 0;          // samples with at least two runs that went into it
  double sigma_a = 0.0;     // what that makes of σ_a (before the config's floor)
};

// Two standard errors of the difference of two masks' medians over `repetitions` runs:
// 2 · √2 · 1.2533 · spread / √repetitions (1.2533: a median's standard error over a mean's).
MeasuredNoise MeasureNoise(const std::vector<RunRecord>& runs, int repetitions);

// The noise model the sequence's decisions use, from what its recorded runs measure. Before any
// sample has two runs, the config's.
NoiseModel SequenceNoise(const FarmConfig& config, const MeasuredNoise& measured);
NoiseModel SequenceNoise(const FarmConfig& config, const SequenceState& state);

}  // namespace maskfarm
