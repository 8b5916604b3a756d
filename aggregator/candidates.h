#pragma once
// Per-class candidate labels from the normalised R (paper, Sec. 3.2, multi-class).

#include "aggregator/normalized_r.h"

#include <cstdint>
#include <vector>

namespace maskfarm {

struct Candidate {
  int class_index = 0;
  // Every threshold that gives this column; thresholds that binarise a column identically share
  // one candidate, so the SLAM evaluates each distinct mask once.
  std::vector<double> thresholds;
  // The candidate's column for its class (frames, 0/1); all other classes are 0 (never masked).
  std::vector<uint8_t> column;
  int masked_frames = 0;
  // True for the constant columns (never / always), offered for every class.
  bool fallback = false;
};

// For each class c: "never mask" and "always mask" (the ends of the threshold range, marked
// fallback), then for each threshold t the column [R_c >= t]. For a class whose R column is
// constant, thresholds mean nothing and only the two constant candidates are offered. Equal
// columns are one candidate. Result: grouped by class, ascending class index.
// With `min_runs` (k0, k1 >= 1), each thresholded column is first projected onto E(l, k0, k1), the
// space the samples came from (see ProjectOntoRuns); {0, 0} keeps the raw [R >= t] columns.
struct MinRuns {
  int k0 = 0, k1 = 0;
};
std::vector<Candidate> BuildCandidates(const NormalizedR& r, const std::vector<double>& thresholds,
                                       MinRuns min_runs = {});

// The nearest-in-spirit member of E(l, k0, k1): runs of 0s shorter than k0 become 1s (a short
// pause of the mask), then runs of 1s shorter than k1 become 0s (a blip). Both steps only merge
// runs, so the result has every 0-run >= k0 and every 1-run >= k1 (when l allows it at all).
void ProjectOntoRuns(std::vector<uint8_t>& column, int k0, int k1);

}  // namespace maskfarm
