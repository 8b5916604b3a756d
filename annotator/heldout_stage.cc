// Held-out evaluation: the label, never mask, always mask and (where the sequence has one) the
// oracle, each run on seeds that no stage before used. Every figure that chose the label came
// from the selection seeds; with a SLAM that is deterministic per seed, the label's in-sample
// score replays the winning candidate's, so only these runs say how good the label is.
#include "annotator/stage.h"
#include "sampler/random.h"

namespace maskfarm {

namespace {

std::vector<PlannedRun> PlanHeldOut(const StageContext& context, const SequenceState& state) {
  const int frames = context.Frames(), classes = context.Classes();
  std::vector<std::pair<std::string, TemporalMask>> items = {
      {kLabelItem, ParseMaskLine(state.label->mask)},
      {kNoMaskItem, TemporalMask(frames, classes, 0)},
      {kFullMaskItem, TemporalMask(frames, classes, 1)}};
  if (context.prepared.oracle) items.emplace_back(kOracleItem, *context.prepared.oracle);
  std::vector<PlannedRun> runs;
  for (auto& [item, mask] : items) {
    const auto shared = std::make_shared<const TemporalMask>(std::move(mask));
    for (int r = 0; r < context.config.EvalRuns(); ++r) {
      runs.push_back({RunKind::kHeldOut, item, r, HeldOutSeed(context.config.seed, context.Name(), r),
                      shared});
    }
  }
  return runs;
}

DerivedRecords NothingDerived(const StageContext&, const SequenceState&) { return {}; }

}  // namespace

uint64_t HeldOutSeed(uint64_t seed, const std::string& sequence, int repetition) {
  // Another stream of the same keyed generator as RunSeed: disjoint from the selection seeds.
  return StreamKey(seed, sequence, 0x484f4c44ULL, static_cast<uint64_t>(repetition)) >> 1;
}

Stage HeldOutStage() {
  return {"heldout", SequenceStage::kHeldOut, SequenceStage::kLabelled, PlanHeldOut,
          NothingDerived};
}

}  // namespace maskfarm
