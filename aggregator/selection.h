#pragma once
// Choosing among evaluated candidates, and assembling the final label.

#include "aggregator/aggregation_options.h"
#include "aggregator/candidates.h"
#include "core/temporal_mask.h"

#include <cstdint>
#include <vector>

namespace maskfarm {

// Index of the winner among candidates of one class, given their scores (same order): the best
// score wins; candidates within the noise of the best (|s - s_best| <= max(sigma_r |s_best|,
// sigma_a)) are equivalent, and among equivalents the one masking the most frames wins (then the
// lower index, so the choice is deterministic). Throws std::invalid_argument on empty or
// mismatched input.
size_t SelectCandidate(const std::vector<double>& scores, const std::vector<int>& masked_frames,
                       const NoiseModel& noise);

struct ClassSelection {
  int class_index = 0;
  size_t candidate = 0;  // index into the candidates passed to SelectPerClass
  double score = 0.0;
};

// Applies SelectCandidate to each class's candidates. `scores[i]` is the score of candidates[i].
std::vector<ClassSelection> SelectPerClass(const std::vector<Candidate>& candidates,
                                           const std::vector<double>& scores,
                                           const NoiseModel& noise);

// The final label: column c is the column of the winner of class c.
TemporalMask ConcatenateLabel(const std::vector<Candidate>& candidates,
                            const std::vector<ClassSelection>& winners, int frames, int classes);

}  // namespace maskfarm
