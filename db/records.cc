#include "db/records.h"

#include "core/enum_names.h"

#include <stdexcept>

namespace maskfarm {

namespace {

constexpr EnumName<RunKind> kRunKindNames[] = {
    {RunKind::kSample, "sample"},
    {RunKind::kCandidate, "candidate"},
    {RunKind::kBaseline, "baseline"},
    {RunKind::kHeldOut, "heldout"},
    {RunKind::kRefinement, "refine"}};

constexpr EnumName<SequenceStage> kStageNames[] = {
    {SequenceStage::kSampling, "sampling"},
    {SequenceStage::kCandidates, "candidates"},
    {SequenceStage::kRefining, "refining"},
    {SequenceStage::kEvaluating, "evaluating"},
    {SequenceStage::kHeldOut, "heldout"},
    {SequenceStage::kLabelled, "labelled"}};

}  // namespace

std::string RunKindName(RunKind kind) { return NameOf(kRunKindNames, kind); }

RunKind ParseRunKind(const std::string& name) {
  return ParseName(kRunKindNames, name, "run kind");
}

std::string SequenceStageName(SequenceStage stage) { return NameOf(kStageNames, stage); }

SequenceStage ParseSequenceStage(const std::string& name) {
  return ParseName(kStageNames, name, "stage");
}

}  // namespace maskfarm
