#include "annotator/stage.h"

#include "sampler/random.h"

#include <stdexcept>

namespace maskfarm {

bool Stage::IsDue(const SequenceState& state) const {
  return state.sequence ? recorded_as && *recorded_as == state.sequence->stage : !recorded_as;
}

void RequireComplete(bool complete, const StageContext& context, const std::string& stage) {
  if (!complete) {
    throw std::logic_error(context.Name() + ": stage " + stage + " derived before its runs");
  }
}

uint64_t RunSeed(uint64_t seed, const std::string& sequence, int repetition) {
  return StreamKey(seed, sequence, 0x52554e53ULL, static_cast<uint64_t>(repetition)) >> 1;
}

void AddRepetitions(const StageContext& context, RunKind kind, const std::string& item,
                    std::shared_ptr<const TemporalMask> mask, std::vector<PlannedRun>& runs) {
  for (int r = 0; r < context.config.runs; ++r) {
    runs.push_back({kind, item, r, RunSeed(context.config.seed, context.Name(), r), mask});
  }
}

}  // namespace maskfarm
