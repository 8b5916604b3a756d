#include "annotator/run_order.h"

#include <algorithm>
#include <map>

namespace maskfarm {

std::vector<std::deque<size_t>> RunLanes(const std::vector<PlannedRun>& runs, size_t workers) {
  std::map<uint64_t, size_t> lane_of_seed;
  for (const PlannedRun& run : runs) lane_of_seed.emplace(run.seed, 0);
  size_t next = 0;
  for (auto& [seed, lane] : lane_of_seed) lane = next++ % std::max<size_t>(1, workers);
  std::map<const TemporalMask*, std::vector<uint32_t>> frame_major;  // repetitions share a mask
  for (const PlannedRun& run : runs) {
    if (run.mask && !frame_major.count(run.mask.get())) frame_major[run.mask.get()] = run.mask->FrameBits();
  }
  static const std::vector<uint32_t> kNoMask;
  auto key = [&](size_t i) -> const std::vector<uint32_t>& {
    return runs[i].mask ? frame_major.at(runs[i].mask.get()) : kNoMask;
  };
  std::vector<size_t> order(runs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (runs[a].seed != runs[b].seed) return runs[a].seed < runs[b].seed;
    return key(a) < key(b);
  });
  std::vector<std::deque<size_t>> lanes(std::max<size_t>(1, workers));
  for (size_t i : order) lanes[lane_of_seed.at(runs[i].seed)].push_back(i);
  return lanes;
}

bool StealHalf(std::vector<std::deque<size_t>>& lanes, size_t empty) {
  auto longest = std::max_element(lanes.begin(), lanes.end(),
                                  [](const auto& a, const auto& b) { return a.size() < b.size(); });
  if (longest->size() < 2) return false;
  const auto half = longest->begin() + static_cast<std::ptrdiff_t>(longest->size() / 2);
  lanes[empty].assign(half, longest->end());
  longest->erase(half, longest->end());
  return true;
}

}  // namespace maskfarm
