#include "aggregator/candidates.h"

#include <algorithm>
#include <numeric>

namespace maskfarm {

namespace {

Candidate MakeCandidate(int cls, std::vector<uint8_t> column, bool fallback) {
  Candidate candidate;
  candidate.class_index = cls;
  candidate.masked_frames = std::accumulate(column.begin(), column.end(), 0);
  candidate.column = std::move(column);
  candidate.fallback = fallback;
  return candidate;
}

}  // namespace

namespace {

// Rewrites every maximal run of `value` shorter than `min_length` to the other value.
void FlipShortRuns(std::vector<uint8_t>& column, uint8_t value, int min_length) {
  size_t start = 0;
  while (start < column.size()) {
    size_t end = start;
    while (end < column.size() && column[end] == column[start]) ++end;
    if (column[start] == value && static_cast<int>(end - start) < min_length &&
        end - start < column.size()) {
      std::fill(column.begin() + static_cast<std::ptrdiff_t>(start),
                column.begin() + static_cast<std::ptrdiff_t>(end), static_cast<uint8_t>(1 - value));
    }
    start = end;
  }
}

}  // namespace

void ProjectOntoRuns(std::vector<uint8_t>& column, int k0, int k1) {
  FlipShortRuns(column, 0, k0);
  FlipShortRuns(column, 1, k1);
}

std::vector<Candidate> BuildCandidates(const NormalizedR& r, const std::vector<double>& thresholds,
                                       MinRuns min_runs) {
  std::vector<Candidate> candidates;
  const auto frames = static_cast<size_t>(r.values.rows());
  for (int c = 0; c < static_cast<int>(r.values.cols()); ++c) {
    const size_t class_begin = candidates.size();
    auto add = [&](std::vector<uint8_t> column, const double* threshold, bool fallback) {
      auto same = std::find_if(candidates.begin() + static_cast<std::ptrdiff_t>(class_begin),
                               candidates.end(),
                               [&](const Candidate& other) { return other.column == column; });
      if (same == candidates.end()) {
        candidates.push_back(MakeCandidate(c, std::move(column), fallback));
        same = candidates.end() - 1;
      }
      if (threshold) same->thresholds.push_back(*threshold);
    };
    // Never and always: the ends of the threshold range (t > 1 and t = 0), so that the label can
    // be either when masking this class only hurts, or never hurts.
    add(std::vector<uint8_t>(frames, 0), nullptr, true);
    add(std::vector<uint8_t>(frames, 1), nullptr, true);
    if (!r.informative[static_cast<size_t>(c)]) continue;  // thresholds mean nothing here
    for (double t : thresholds) {
      std::vector<uint8_t> column(frames);
      for (size_t f = 0; f < frames; ++f) {
        column[f] = r.values(static_cast<Eigen::Index>(f), c) >= t ? 1 : 0;
      }
      if (min_runs.k0 > 0 && min_runs.k1 > 0) ProjectOntoRuns(column, min_runs.k0, min_runs.k1);
      add(std::move(column), &t, false);
    }
  }
  return candidates;
}

}  // namespace maskfarm
