#include "orbvo/feature_selection.h"

#include "orbvo/orbslam2_extractor.h"

#include <algorithm>

namespace maskfarm {

void SelectFeatures(const FrameFeatures& frame, int cells, uint32_t applied_classes, int budget,
                    std::vector<uint32_t>& selected) {
  selected.clear();
  if (frame.kept_in) {
    // ORB-SLAM2's extractor ran for this set of masked classes at build time.
    const uint32_t set = MaskedSet(applied_classes, frame.present);
    for (uint32_t i = 0; i < frame.count; ++i) {
      if ((frame.kept_in[i] >> set) & 1u) selected.push_back(i);
    }
    return;
  }
  // The pool is sorted by cell: one pass finds each cell's available features.
  thread_local std::vector<uint32_t> available;
  thread_local std::vector<uint32_t> begin;  // into `available`, per cell
  available.clear();
  begin.assign(static_cast<size_t>(cells) + 1, 0);
  for (uint32_t i = 0; i < frame.count; ++i) {
    if (frame.classes[i] & applied_classes) continue;
    available.push_back(i);
    ++begin[frame.cell[i] + 1u];
  }
  for (int c = 0; c < cells; ++c) begin[static_cast<size_t>(c) + 1] += begin[static_cast<size_t>(c)];
  if (static_cast<int>(available.size()) <= budget) {
    selected = available;
    return;
  }
  // Smallest quota q with sum_c min(count_c, q) >= budget.
  auto taken = [&](uint32_t q) {
    size_t total = 0;
    for (int c = 0; c < cells; ++c) {
      total += std::min<uint32_t>(begin[static_cast<size_t>(c) + 1] - begin[static_cast<size_t>(c)], q);
    }
    return total;
  };
  uint32_t lo = 0, hi = 1;
  while (taken(hi) < static_cast<size_t>(budget)) hi *= 2;
  while (hi - lo > 1) {
    const uint32_t mid = (lo + hi) / 2;
    (taken(mid) >= static_cast<size_t>(budget) ? hi : lo) = mid;
  }
  // Every cell gets min(count, q - 1), then cells with more take one more until the budget is met
  // (in cell order, so the choice is deterministic).
  const uint32_t base = hi - 1;
  size_t extra = static_cast<size_t>(budget) - taken(base);
  for (int c = 0; c < cells; ++c) {
    const uint32_t b = begin[static_cast<size_t>(c)];
    const uint32_t count = begin[static_cast<size_t>(c) + 1] - b;
    uint32_t take = std::min(count, base);
    if (count > base && extra > 0) {
      ++take;
      --extra;
    }
    for (uint32_t k = 0; k < take; ++k) selected.push_back(available[b + k]);
  }
}

}  // namespace maskfarm
