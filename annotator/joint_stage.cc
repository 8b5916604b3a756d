// Classes decided jointly (docs/method.md): the paper evaluates each class's candidates with the
// other classes unmasked, so a class whose best mask depends on another's (a parked car that only
// matters once the walking person is masked) is chosen for a situation the label never has. Here
// the classes are decided one after another, strongest evidence first (the range of the class's
// raw R), each class's candidates run with the winners decided before it applied, and each winner
// fixed once chosen. The stage plans in rounds: one class per round.
#include "aggregator/selection.h"
#include "annotator/sequence_noise.h"
#include "annotator/stage.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace maskfarm {

namespace {

// Class indices, strongest evidence first (ties: lower index).
std::vector<int> DecisionOrder(const SequenceState& state, int classes) {
  std::vector<double> evidence(static_cast<size_t>(classes), 0.0);
  for (const RColumnRecord& column : state.r_columns) {
    if (!column.informative || column.r.empty()) continue;
    const auto [lo, hi] = std::minmax_element(column.r.begin(), column.r.end());
    evidence[static_cast<size_t>(column.class_index)] = *hi - *lo;
  }
  std::vector<int> order(static_cast<size_t>(classes));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return evidence[static_cast<size_t>(a)] > evidence[static_cast<size_t>(b)];
  });
  return order;
}

struct JointDecision {
  std::vector<PlannedRun> runs;                  // every candidate run planned so far
  TemporalMask label;                            // winners of the decided classes
  std::vector<const CandidateRecord*> winners;   // per class; null while undecided
  std::vector<double> winner_scores;
  bool complete = false;                         // every class decided
};

// Replays the decisions the recorded runs allow, in order, and plans the next class's runs.
JointDecision Decide(const StageContext& context, const SequenceState& state) {
  JointDecision d;
  d.label = TemporalMask(context.Frames(), context.Classes(), 0);
  d.winners.assign(static_cast<size_t>(context.Classes()), nullptr);
  d.winner_scores.assign(static_cast<size_t>(context.Classes()), 0.0);
  const auto scores = state.ItemScores();
  const auto recorded = state.RunKeys();
  const NoiseModel noise = SequenceNoise(context.config, state);
  for (int cls : DecisionOrder(state, context.Classes())) {
    std::vector<const CandidateRecord*> members;
    std::vector<double> values;
    std::vector<int> masked;
    bool all_recorded = true;
    for (const CandidateRecord& c : state.candidates) {
      if (c.class_index != cls) continue;
      TemporalMask mask = d.label;
      SetColumnFromText(mask, cls, c.column);
      // Named by the mask too: it holds the winners decided before, and a maskfarm whose rules
      // decide them otherwise must not read this candidate's runs as its own.
      const std::string item = CandidateItem(c.class_index, c.index) + "." + MaskItem(mask);
      AddRepetitions(context, RunKind::kCandidate, item,
                     std::make_shared<const TemporalMask>(std::move(mask)), d.runs);
      const auto score = scores.find({RunKind::kCandidate, item});
      for (int r = 0; r < context.config.runs; ++r) {
        all_recorded &= recorded.count({RunKind::kCandidate, item, r}) == 1;
      }
      members.push_back(&c);
      values.push_back(score == scores.end() ? 0.0 : score->second);
      masked.push_back(c.masked_frames);
    }
    if (!all_recorded) return d;  // this round: the runs of class `cls`
    const size_t pick = SelectCandidate(values, masked, noise);
    d.winners[static_cast<size_t>(cls)] = members[pick];
    d.winner_scores[static_cast<size_t>(cls)] = values[pick];
    SetColumnFromText(d.label, cls, members[pick]->column);
  }
  d.complete = true;
  return d;
}

DerivedRecords SelectJointLabel(const StageContext& context, const SequenceState& state) {
  const JointDecision d = Decide(context, state);
  RequireComplete(d.complete, context, "candidates");
  DerivedRecords derived;
  LabelRecord& label = derived.label.emplace();
  label.sequence = context.Name();
  label.mask = FormatMaskLine(d.label);
  for (size_t c = 0; c < d.winners.size(); ++c) {
    label.chosen_candidates.push_back(d.winners[c]->index);
    label.chosen_scores.push_back(d.winner_scores[c]);
  }
  label.lambda = context.prepared.lambda;
  return derived;
}

}  // namespace

Stage JointCandidateStage() {
  return StageOfRounds("candidates", SequenceStage::kCandidates, SequenceStage::kEvaluating, Decide,
                       SelectJointLabel);
}

}  // namespace maskfarm
