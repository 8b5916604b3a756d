#include "evaluation/association.h"

#include "core/enum_names.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace maskfarm {

namespace {

constexpr EnumName<AssociationKind> kAssociationNames[] = {
    {AssociationKind::kTum, "tum"},
    {AssociationKind::kNearest, "nearest"},
    {AssociationKind::kIndex, "index"}};

}  // namespace

AssociationKind ParseAssociationKind(const std::string& name) {
  return ParseName(kAssociationNames, name, "association");
}

std::string AssociationName(AssociationKind kind) { return NameOf(kAssociationNames, kind); }

double DefaultMaxDt(AssociationKind kind) {
  return kind == AssociationKind::kNearest ? kNearestMaxDt : kTumMaxDt;
}

Matches AssociateTum(const std::vector<double>& reference, const std::vector<double>& estimate,
                     double max_dt) {
  // Candidates are found by binary search in the sorted reference stamps instead of over all
  // pairs; the candidate set and its order are the same as evaluate_ate.py's.
  struct Candidate {
    double diff;
    double ref_stamp, est_stamp;
    size_t ref, est;
  };
  std::vector<Candidate> candidates;
  for (size_t e = 0; e < estimate.size(); ++e) {
    const double b = estimate[e];
    auto it = std::lower_bound(reference.begin(), reference.end(), b - max_dt);
    for (; it != reference.end() && *it <= b + max_dt; ++it) {
      const double diff = std::abs(*it - b);
      if (diff < max_dt) {
        candidates.push_back({diff, *it, b, static_cast<size_t>(it - reference.begin()), e});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return std::tie(x.diff, x.ref_stamp, x.est_stamp) < std::tie(y.diff, y.ref_stamp, y.est_stamp);
  });
  std::vector<bool> ref_used(reference.size(), false), est_used(estimate.size(), false);
  Matches matches;
  for (const Candidate& c : candidates) {
    if (ref_used[c.ref] || est_used[c.est]) continue;
    ref_used[c.ref] = est_used[c.est] = true;
    matches.emplace_back(c.ref, c.est);
  }
  std::sort(matches.begin(), matches.end());
  return matches;
}

namespace {

// For each stamp of `shorter`, the index of its nearest stamp in the sorted `longer` (the lower
// index on a tie, as numpy's argmin), kept when within max_dt.
std::vector<std::pair<size_t, size_t>> NearestPairs(const std::vector<double>& shorter,
                                                    const std::vector<double>& longer,
                                                    double max_dt) {
  std::vector<std::pair<size_t, size_t>> pairs;
  if (longer.empty()) return pairs;
  for (size_t s = 0; s < shorter.size(); ++s) {
    const double t = shorter[s];
    const size_t upper = static_cast<size_t>(
        std::lower_bound(longer.begin(), longer.end(), t) - longer.begin());
    size_t best = std::min(upper, longer.size() - 1);
    if (upper > 0 && std::abs(longer[upper - 1] - t) <= std::abs(longer[best] - t)) {
      best = upper - 1;
    }
    while (best > 0 && longer[best - 1] == longer[best]) --best;  // the first of equal stamps
    if (std::abs(longer[best] - t) <= max_dt) pairs.emplace_back(s, best);
  }
  return pairs;
}

}  // namespace

Matches AssociateNearest(const std::vector<double>& reference, const std::vector<double>& estimate,
                         double max_dt) {
  Matches matches;
  if (reference.size() >= estimate.size()) {
    for (auto [e, r] : NearestPairs(estimate, reference, max_dt)) matches.emplace_back(r, e);
  } else {
    matches = NearestPairs(reference, estimate, max_dt);
  }
  std::stable_sort(matches.begin(), matches.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  return matches;
}

Matches AssociateByIndex(size_t reference_size, size_t estimate_size) {
  if (reference_size != estimate_size) {
    throw std::invalid_argument("association by index needs as many estimated poses as reference "
                                "poses: " + std::to_string(estimate_size) + " vs " +
                                std::to_string(reference_size));
  }
  Matches matches;
  for (size_t i = 0; i < reference_size; ++i) matches.emplace_back(i, i);
  return matches;
}

}  // namespace maskfarm
