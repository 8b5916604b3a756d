// Refinement of the selected label by SLAM-evaluated search (docs/method.md): R is a linear,
// noisy attribution, and no threshold of it need cut out exactly the frames that matter. Starting
// from the selected label (or the best mask with constant class columns, when that beats it past
// the noise gate), each round tries every label one move away (a run boundary of a class moved by
// `step` frames either way, the ends of the sequence counting as boundaries; a run removed; at
// long steps, a run opened), each projected back onto E(l, k0, k1); the best move is taken when it
// beats the current label by more than the noise gate on the selection seeds, and otherwise the
// step halves, from a quarter of the sequence down. It stops at step 0 or when the next round
// would exceed refine_budget SLAM runs; a constant mask, when it beats the result past the noise
// gate on the same seeds, is the label. The stage plans in rounds: each round is a function of
// the runs recorded before it, so a resumed job replays the same decisions and reaches the same
// label.
#include "aggregator/aggregation_options.h"
#include "aggregator/candidates.h"
#include "annotator/sequence_noise.h"
#include "annotator/stage.h"

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

namespace maskfarm {

namespace {

std::vector<uint8_t> ColumnOf(const TemporalMask& mask, int cls) {
  return std::vector<uint8_t>(mask.Column(cls), mask.Column(cls) + mask.frames);
}

// The frames where a run starts (0 included) and the end, l.
std::vector<int> Boundaries(const std::vector<uint8_t>& column) {
  std::vector<int> b = {0};
  for (size_t f = 1; f < column.size(); ++f) {
    if (column[f] != column[f - 1]) b.push_back(static_cast<int>(f));
  }
  b.push_back(static_cast<int>(column.size()));
  return b;
}

// Adds `column` as class `cls` of `label` to `moves`, projected onto E(l, k0, k1), unless seen.
void AddMove(const TemporalMask& label, int cls, std::vector<uint8_t> column, int k0, int k1,
             std::set<std::vector<uint8_t>>& seen, std::vector<TemporalMask>& moves) {
  ProjectOntoRuns(column, k0, k1);
  TemporalMask candidate = label;
  std::copy(column.begin(), column.end(), candidate.Column(cls));
  if (seen.insert(candidate.bits).second) moves.push_back(std::move(candidate));
}

// The runs of a column as [begin, end) pairs.
std::vector<std::pair<int, int>> Runs(const std::vector<uint8_t>& column) {
  const std::vector<int> b = Boundaries(column);
  std::vector<std::pair<int, int>> runs;
  for (size_t i = 0; i + 1 < b.size(); ++i) runs.emplace_back(b[i], b[i + 1]);
  return runs;
}

// `column` with frames [from, to) set to `value`.
std::vector<uint8_t> Painted(std::vector<uint8_t> column, int from, int to, uint8_t value) {
  std::fill(column.begin() + from, column.begin() + to, value);
  return column;
}

// Splits: inside every run, a run of the other value of max(k, step) frames at every `step`-th
// frame, so that a constant column can open a run anywhere, at the scale of the step.
void AddSplits(const TemporalMask& label, int cls, const std::vector<uint8_t>& column, int step,
               int k0, int k1, std::set<std::vector<uint8_t>>& seen, std::vector<TemporalMask>& moves) {
  for (const auto& [begin, end] : Runs(column)) {
    const uint8_t other = static_cast<uint8_t>(1 - column[static_cast<size_t>(begin)]);
    const int length = std::max(other ? k1 : k0, step);
    for (int at = begin; at + length <= end; at += step) {
      AddMove(label, cls, Painted(column, at, at + length, other), k0, k1, seen, moves);
    }
  }
}

// Removals: every run flipped whole (merged into its neighbours), a jump that boundary moves
// would need many significant steps for: a wrong run at the start of a label is often only
// slightly harmful per step, and never removed one step at a time.
void AddRemovals(const TemporalMask& label, int cls, const std::vector<uint8_t>& column, int k0,
                 int k1, std::set<std::vector<uint8_t>>& seen, std::vector<TemporalMask>& moves) {
  const auto runs = Runs(column);
  if (runs.size() < 2) return;  // flipping a constant column is the other constant: a split covers it
  for (const auto& [begin, end] : runs) {
    const uint8_t other = static_cast<uint8_t>(1 - column[static_cast<size_t>(begin)]);
    AddMove(label, cls, Painted(column, begin, end, other), k0, k1, seen, moves);
  }
}

// Boundary moves: each run boundary (the ends of the sequence count) moved by `step` frames either
// way; the frames passed over take the value of the run on the other side (at the ends of the
// sequence, the opposite of the run there).
void AddBoundaryMoves(const TemporalMask& label, int cls, const std::vector<uint8_t>& column,
                      int step, int k0, int k1, std::set<std::vector<uint8_t>>& seen,
                      std::vector<TemporalMask>& moves) {
  for (int b : Boundaries(column)) {
    for (int direction : {-1, +1}) {
      const int from = direction < 0 ? std::max(0, b - step) : b;
      const int to = direction < 0 ? b : std::min(label.frames, b + step);
      if (from >= to) continue;
      const int beyond = direction < 0 ? b : b - 1;
      const bool inside = beyond >= 0 && beyond < label.frames;
      const uint8_t value = inside ? column[static_cast<size_t>(beyond)]
                                   : static_cast<uint8_t>(1 - column[static_cast<size_t>(from)]);
      AddMove(label, cls, Painted(column, from, to, value), k0, k1, seen, moves);
    }
  }
}

// Every distinct label one move away inside E(l, k0, k1): a run boundary moved by `step` frames,
// a run removed, or (with `splits`) a run opened.
std::vector<TemporalMask> Moves(const TemporalMask& label, int step, int k0, int k1, bool splits) {
  std::vector<TemporalMask> moves;
  std::set<std::vector<uint8_t>> seen = {label.bits};
  for (int c = 0; c < label.classes; ++c) {
    const std::vector<uint8_t> column = ColumnOf(label, c);
    if (splits) AddSplits(label, c, column, step, k0, k1, seen, moves);
    AddRemovals(label, c, column, k0, k1, seen, moves);
    AddBoundaryMoves(label, c, column, step, k0, k1, seen, moves);
  }
  return moves;
}

long MaskedFrames(const TemporalMask& mask) {
  return static_cast<long>(std::count(mask.bits.begin(), mask.bits.end(), uint8_t{1}));
}

// The masked runs of all classes together.
size_t MaskedRuns(const TemporalMask& mask) {
  size_t count = 0;
  for (int c = 0; c < mask.classes; ++c) {
    const std::vector<uint8_t> column = ColumnOf(mask, c);
    for (const auto& run : Runs(column)) count += column[static_cast<size_t>(run.first)];
  }
  return count;
}

// The move a round takes, if any: the best one, when it beats the current label past the noise
// gate; else the one masking the fewest frames among those that mask fewer than the current label
// and score within the noise of the best label taken so far (`anchor`), without more masked runs
// than the current label. Masking only where it matters is what the motion truth marks, and a label
// equivalent for the SLAM that masks less takes fewer features away on frames where masking is not
// needed; measuring against the anchor, not the current label, keeps the losses of such steps from
// adding up. A new run must be earned past the noise gate: a gap cut into a masked run at no cost
// (a walking person the SLAM happens not to map) is a decision the frames give no reason for, and
// a network trained on the label would have to learn it.
std::optional<size_t> ChooseMove(const std::vector<TemporalMask>& moves, const std::vector<double>& scores,
                                 const TemporalMask& label, double score, double anchor,
                                 const NoiseModel& noise) {
  const auto best = std::max_element(scores.begin(), scores.end());
  if (best != scores.end() && *best > score && noise.Significant(score, *best)) {
    return static_cast<size_t>(best - scores.begin());
  }
  std::optional<size_t> thinner;
  const long masked = MaskedFrames(label);
  const size_t masked_runs = MaskedRuns(label);
  for (size_t m = 0; m < moves.size(); ++m) {
    const long frames = MaskedFrames(moves[m]);
    const bool within = scores[m] >= anchor || !noise.Significant(anchor, scores[m]);
    if (frames >= masked || !within || MaskedRuns(moves[m]) > masked_runs) continue;
    if (!thinner || frames < MaskedFrames(moves[*thinner]) ||
        (frames == MaskedFrames(moves[*thinner]) && scores[m] > scores[*thinner])) {
      thinner = m;
    }
  }
  return thinner;
}

struct Refinement {
  std::vector<PlannedRun> runs;  // every refinement run planned so far
  TemporalMask label;            // the best label found
  bool complete = false;
};

// What the recorded refinement runs say, and every mask scored so far: a move back to an earlier
// label is not run again (same seeds, same score). A refinement run is named by its mask
// (MaskItem), not by the round and move that first tried it; maskfarm until 2026-12-20 named them
// "r<round>.<move>", which match no name here, so a refinement they began is searched again from
// its selected label.
struct RecordedMoves {
  const StageContext& context;
  std::map<std::pair<RunKind, std::string>, double> scores;
  std::set<Database::RunKey> recorded;
  std::map<std::vector<uint8_t>, double> evaluated;

  bool Done(const std::string& item) const {
    for (int rep = 0; rep < context.config.runs; ++rep) {
      if (!recorded.count({RunKind::kRefinement, item, rep})) return false;
    }
    return true;
  }
  long Fresh(const std::vector<TemporalMask>& moves) const {
    long fresh = 0;
    for (const TemporalMask& m : moves) fresh += !evaluated.count(m.bits);
    return fresh;
  }
  // Plans the round's masks not scored before, into `runs`.
  void Plan(const std::vector<TemporalMask>& moves, std::vector<PlannedRun>& runs) const {
    for (const TemporalMask& move : moves) {
      if (evaluated.count(move.bits)) continue;
      AddRepetitions(context, RunKind::kRefinement, MaskItem(move), std::make_shared<const TemporalMask>(move), runs);
    }
  }
  // The round's scores, or nothing while some of its runs are not recorded.
  std::optional<std::vector<double>> Scores(const std::vector<TemporalMask>& moves) {
    std::vector<double> result;
    for (const TemporalMask& move : moves) {
      auto known = evaluated.find(move.bits);
      if (known == evaluated.end()) {
        const std::string item = MaskItem(move);
        if (!Done(item)) return std::nullopt;
        known = evaluated.emplace(move.bits, scores.at({RunKind::kRefinement, item})).first;
      }
      result.push_back(known->second);
    }
    return result;
  }
};

// The masks whose every class column is constant, other than never and always masking (the
// sampling stage ran those): a class masked throughout and the others never, and the like. A
// selection made from a few samples can miss what they give: on two-class-63 of
// bench/learned_masks.sh (30 samples, two classes; 2026-12-20) no sample scored above 0.136 and
// the search from the selected label reached 0.239, while the person masked throughout and the
// car never scores 0.949 (the oracle 0.965). Every combination up to three classes; beyond, the
// 2C masks that mask one class only or all classes but one.
std::vector<TemporalMask> ClassConstantMasks(int frames, int classes) {
  std::vector<uint32_t> combinations;
  if (classes <= 3) {
    for (uint32_t c = 1; c + 1 < (1u << classes); ++c) combinations.push_back(c);
  } else {
    const uint32_t all = (1u << classes) - 1;
    for (int c = 0; c < classes; ++c) combinations.insert(combinations.end(), {1u << c, all & ~(1u << c)});
  }
  std::vector<TemporalMask> masks;
  for (const uint32_t masked : combinations) {
    TemporalMask mask(frames, classes);
    for (int c = 0; c < classes; ++c) {
      if (masked >> c & 1u) std::fill(mask.Column(c), mask.Column(c) + frames, uint8_t{1});
    }
    masks.push_back(std::move(mask));
  }
  return masks;
}

// Never and always masking, with their scores on the selection seeds, when the sampling stage
// recorded them.
std::vector<std::pair<TemporalMask, double>> Baselines(
    const std::map<std::pair<RunKind, std::string>, double>& scores, const TemporalMask& shape) {
  std::vector<std::pair<TemporalMask, double>> baselines;
  for (const auto& [item, fill] : {std::pair{kNoMaskItem, uint8_t{0}}, std::pair{kFullMaskItem, uint8_t{1}}}) {
    const auto baseline = scores.find({RunKind::kBaseline, item});
    if (baseline != scores.end()) baselines.emplace_back(TemporalMask(shape.frames, shape.classes, fill), baseline->second);
  }
  return baselines;
}

// The best of the constant masks becomes the label when it beats the label past the noise gate on
// the same seeds. At the start, so that the search moves from the best mask known; at the end,
// because with a SLAM as noisy as ORB-SLAM2 (sigma_a 0.012 on inversion-9191) the tie rule's steps
// may lose up to a gate against the best label taken.
void TakeBetterConstant(const std::vector<std::pair<TemporalMask, double>>& constants,
                        const NoiseModel& noise, TemporalMask& label, double& score) {
  const std::pair<TemporalMask, double>* best = nullptr;
  for (const auto& constant : constants) {
    if (!best || constant.second > best->second) best = &constant;
  }
  if (best && best->second > score && noise.Significant(score, best->second)) {
    label = best->first;
    score = best->second;
  }
}

// Replays the search as far as the recorded runs allow; plans the next round.
Refinement Replay(const StageContext& context, const SequenceState& state) {
  const FarmConfig& config = context.config;
  Refinement r;
  r.label = ParseMaskLine(state.label->mask);
  if (config.runs > config.RefineBudget()) {  // no room even to score the selected label
    r.complete = true;
    return r;
  }
  RecordedMoves record{context, state.ItemScores(), state.RunKeys(), {}};
  // Round 0: the selected label and the class-constant masks (when the budget has room for them),
  // on the same seeds as every move.
  std::vector<TemporalMask> starts = {r.label};
  for (TemporalMask& constant : ClassConstantMasks(r.label.frames, r.label.classes)) {
    if (!(constant == r.label)) starts.push_back(std::move(constant));
  }
  if (static_cast<long>(starts.size()) * config.runs > config.RefineBudget()) starts.resize(1);
  record.Plan(starts, r.runs);
  const auto start_scores = record.Scores(starts);
  if (!start_scores) return r;
  std::vector<std::pair<TemporalMask, double>> constants = Baselines(record.scores, r.label);
  for (size_t i = 1; i < starts.size(); ++i) constants.emplace_back(starts[i], (*start_scores)[i]);
  double score = start_scores->front();
  const NoiseModel noise = SequenceNoise(config, state);
  TakeBetterConstant(constants, noise, r.label, score);
  double anchor = score;  // the best score of a label taken
  // Coarse to fine: the first steps are long enough for one move to gain more than the noise
  // gate; splits (which open runs) only at steps of at least a shortest run.
  const int shortest = std::max(1, std::min(config.k0, config.k1));
  int step = std::max(shortest, r.label.frames / 4);
  while (step >= 1) {
    const std::vector<TemporalMask> moves = Moves(r.label, step, config.k0, config.k1, step >= shortest);
    const long fresh = record.Fresh(moves);
    if (fresh == 0) {
      step /= 2;
      continue;
    }
    if (static_cast<long>(r.runs.size()) + fresh * config.runs > config.RefineBudget()) break;
    record.Plan(moves, r.runs);
    const auto move_scores = record.Scores(moves);
    if (!move_scores) return r;  // this round's runs are the next to do
    if (const auto chosen = ChooseMove(moves, *move_scores, r.label, score, anchor, noise)) {
      r.label = moves[*chosen];
      score = (*move_scores)[*chosen];
      anchor = std::max(anchor, score);
    } else {
      step /= 2;
    }
  }
  TakeBetterConstant(constants, noise, r.label, score);
  r.complete = true;
  return r;
}

}  // namespace

Stage RefinementStage() {
  // Derives the label record as selected, with the refined mask, the selection's kept beside it.
  auto record_refined = [](const StageContext& context, const SequenceState& state) {
    const Refinement r = Replay(context, state);
    RequireComplete(r.complete, context, "refine");
    DerivedRecords derived;
    derived.label = *state.label;
    derived.label->selected_mask = state.label->mask;
    derived.label->mask = FormatMaskLine(r.label);
    return derived;
  };
  return StageOfRounds("refine", SequenceStage::kRefining, SequenceStage::kEvaluating, Replay,
                       record_refined);
}

}  // namespace maskfarm
