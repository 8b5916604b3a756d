#pragma once
// One SLAM run a stage needs: its key in the database, its seed and the temporal mask it applies.

#include "core/temporal_mask.h"
#include "db/database.h"

#include <cstdint>
#include <memory>
#include <string>

namespace maskfarm {

// The items of baseline runs: never mask, always mask, and the final label run the same way.
inline constexpr char kNoMaskItem[] = "no_mask";
inline constexpr char kFullMaskItem[] = "full_mask";
inline constexpr char kLabelItem[] = "label";
// The motion truth of a synthetic sequence, evaluated beside them (held out).
inline constexpr char kOracleItem[] = "oracle";

// The item of candidate `index` of class `cls`: "c<class>.<index>".
inline std::string CandidateItem(int cls, int index) {
  return "c" + std::to_string(cls) + "." + std::to_string(index);
}

// "m" and 16 hex digits of a hash of `mask`: the item of a run named by the mask it ran (a
// refinement move; in the joint stage, after the candidate's own name), so that a job resumed by a
// maskfarm whose rules walk another path finds each mask's runs wherever it meets that mask and can
// take no mask's score for another's.
std::string MaskItem(const TemporalMask& mask);

struct PlannedRun {
  RunKind kind = RunKind::kSample;
  std::string item;  // see RunRecord::item
  int repetition = 0;
  uint64_t seed = 0;
  // Shared by the repetitions of one item: a mask of 10^5 frames x 7 classes is 700 kB.
  std::shared_ptr<const TemporalMask> mask;

  Database::RunKey Key() const { return {kind, item, repetition}; }
};

}  // namespace maskfarm
