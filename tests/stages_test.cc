// The farm's stages and job loop on an in-memory database, with runs done in-process by a
// scoring rule whose best mask is known: no worker processes, no SLAM, no timing.
#include "annotator/annotation_job.h"
#include "annotator/planned_run.h"
#include "db/database.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

using namespace maskfarm;

namespace {

constexpr int kFrames = 80;

// A sequence that exists only in memory: the stages need its name, frames and classes.
PreparedSequence MemorySequence(int classes) {
  PreparedSequence p;
  p.sequence.name = "unit";
  p.sequence.root = "/nowhere/unit";
  p.sequence.layout = SequenceLayout::kSynthetic;
  for (int f = 0; f < kFrames; ++f) p.sequence.frames.push_back({0.1 * f, f + 1, "f.png", "", ""});
  for (int c = 0; c < classes; ++c) p.sequence.classes.push_back("class" + std::to_string(c));
  p.lambda = 10.0;
  p.data_hash = "0123456789abcdef";
  return p;
}

FarmConfig SmallConfig() {
  FarmConfig config;
  config.samples = 40;
  config.runs = 2;
  config.k0 = 8;
  config.k1 = 8;
  config.seed = 5;
  return config;
}

// Masking class 0 helps on frames [30, 50) and hurts elsewhere; class 1 always hurts a little.
// The repetition adds a small, mask-independent offset, as common random numbers do.
// With `coupled`, masking class 1 helps only where class 0 is masked too (and hurts elsewhere):
// the case the paper's per-class selection, with the other classes unmasked, cannot see.
double KnownScore(const PlannedRun& run, bool coupled = false) {
  const TemporalMask& m = *run.mask;
  double score = 0.4 + 0.001 * run.repetition;
  for (int f = 0; f < m.frames; ++f) {
    const bool helps = f >= 30 && f < 50;
    if (m.At(f, 0)) score += helps ? 0.025 : -0.01;
    if (m.classes > 1 && m.At(f, 1)) score += coupled ? (m.At(f, 0) ? 0.01 : -0.01) : -0.002;
  }
  return score;
}

// Masking class 0 helps on frames [28, 60) but on [36, 46), where it makes no difference, as it
// makes none on [20, 28); it hurts elsewhere. Class 1 always hurts a little.
double ScoreWithIndifferentFrames(const PlannedRun& run) {
  const TemporalMask& m = *run.mask;
  double score = 0.4 + 0.001 * run.repetition;
  for (int f = 0; f < m.frames; ++f) {
    const bool indifferent = (f >= 20 && f < 28) || (f >= 36 && f < 46);
    const bool helps = f >= 28 && f < 60 && !indifferent;
    if (m.At(f, 0) && !indifferent) score += helps ? 0.025 : -0.01;
    if (m.classes > 1 && m.At(f, 1)) score -= 0.002;
  }
  return score;
}

// Does runs in-process; `stop_after` recorded runs in all, it throws as a kill would.
struct InProcessRuns {
  long stop_after = -1;
  RunStatus status = RunStatus::kOk;  // of every run, as a SLAM (or what starts it) would end
  bool only_every_third_sample = false;  // `status` only for samples 0, 3, 6, ...
  bool coupled = false;                  // the scoring rule's classes interact (KnownScore)
  bool indifferent_frames = false;       // ScoreWithIndifferentFrames instead of KnownScore
  bool label_lost = false;               // the label stage's runs of the label are lost
  std::optional<TemporalMask> bonus_mask;  // a mask whose score gets `bonus` on top
  double bonus = 0.0;
  long done = 0;
  std::multiset<std::string> keys;  // every run done, to check none is done twice

  void operator()(const std::vector<PlannedRun>& runs, const std::string&, const RecordRun& record) {
    for (const PlannedRun& run : runs) {
      if (done == stop_after) throw std::runtime_error("killed");
      RunRecord r;
      r.sequence = "unit";
      r.kind = run.kind;
      r.item = run.item;
      r.repetition = run.repetition;
      r.seed = run.seed;
      r.frames = run.mask->frames;
      r.tracked = r.frames;
      r.tracking_rate = 1.0;
      const bool hit = !only_every_third_sample ||
                       (run.kind == RunKind::kSample && std::stoi(run.item) % 3 == 0);
      r.status = hit ? status : RunStatus::kOk;
      if (label_lost && run.kind == RunKind::kBaseline && run.item == kLabelItem) r.status = RunStatus::kLost;
      if (r.status == RunStatus::kOk) {
        r.usm = indifferent_frames ? ScoreWithIndifferentFrames(run) : KnownScore(run, coupled);
        if (bonus_mask && *run.mask == *bonus_mask) *r.usm += bonus;
        r.score = *r.usm;
      }
      r.stderr_tail = r.status == RunStatus::kOk ? "" : "slam: cannot open the list\n";
      record(r);
      keys.insert(RunKindName(run.kind) + "/" + run.item + "/" + std::to_string(run.repetition));
      ++done;
    }
  }
  ExecuteRuns Execute() {
    return [this](const std::vector<PlannedRun>& runs, const std::string& what, const RecordRun& record) {
      (*this)(runs, what, record);
    };
  }
};

// SmallConfig with the refinement and its budget.
FarmConfig RefinedConfig(int refine_budget) {
  FarmConfig config = SmallConfig();
  config.method = "refined";
  config.refine_budget = refine_budget;
  return config;
}

// The sequence annotated to the end with `config`'s stages, in a database of its own.
SequenceState Annotated(const PreparedSequence& p, const FarmConfig& config, InProcessRuns& runs) {
  Database db(":memory:");
  REQUIRE_FALSE(AdvanceSequence(db, {p, config}, AnnotationStages(config), runs.Execute()));
  return LoadState(db, "unit");
}

// The stage of `stages` called `name` (it must be there).
const Stage& StageNamed(const StageList& stages, const std::string& name) {
  const auto stage = std::find_if(stages.begin(), stages.end(), [&](const Stage& s) { return s.name == name; });
  REQUIRE(stage != stages.end());
  return *stage;
}

// Every item's mask over the plans it is shown: an item that comes back with another mask fails,
// as it would if a resumed job read one mask's runs as another's.
struct OneMaskPerItem {
  std::map<std::string, std::vector<uint8_t>> mask_of;
  void Check(const std::vector<PlannedRun>& plan) {
    for (const PlannedRun& run : plan) {
      const auto known = mask_of.emplace(run.item, run.mask->bits).first;
      INFO("item " << run.item);
      REQUIRE(known->second == run.mask->bits);
    }
  }
};

// kFrames x 2 classes, class `cls` masked on every frame and the other on none.
TemporalMask OneClassMasked(int cls) {
  TemporalMask mask(kFrames, 2);
  std::fill(mask.Column(cls), mask.Column(cls) + kFrames, uint8_t{1});
  return mask;
}

// Everything a job records, without run times.
std::string Recorded(const Database& db) {
  std::string out;
  for (const SequenceRecord& s : db.Sequences()) out += s.name + " " + SequenceStageName(s.stage) + "\n";
  for (const SampleRecord& s : db.Samples("unit")) out += std::to_string(s.index) + " " + s.mask + "\n";
  for (const RunRecord& r : db.Runs("unit")) {
    out += RunKindName(r.kind) + " " + r.item + " " + std::to_string(r.repetition) + " " +
           std::to_string(r.seed) + " " + std::to_string(r.score) + "\n";
  }
  for (const RColumnRecord& r : db.RColumns("unit")) {
    for (double v : r.r) out += std::to_string(v) + " ";
    out += "\n";
  }
  for (const CandidateRecord& c : db.Candidates("unit")) out += c.column + "\n";
  if (const auto label = db.FindLabel("unit")) out += "label " + label->mask + "\n";
  return out;
}

}  // namespace

TEST_CASE("stages: the start stage records the sampled masks, sampling plans both baselines and every sample", "[stages]") {
  Database db(":memory:");
  const PreparedSequence p = MemorySequence(1);
  const FarmConfig config = SmallConfig();
  const StageContext context{p, config};
  const StageList stages = PaperStages();
  InProcessRuns runs;
  runs.stop_after = 0;
  REQUIRE_THROWS_WITH(AdvanceSequence(db, context, stages, runs.Execute()), "killed");

  const SequenceState state = LoadState(db, "unit");
  REQUIRE(state.sequence);
  REQUIRE(state.sequence->stage == SequenceStage::kSampling);
  REQUIRE(state.sequence->config_hash == config.Hash());
  REQUIRE(state.samples.size() == 40);
  for (const SampleRecord& s : state.samples) {
    REQUIRE(ColumnRespectsRuns(ParseMaskLine(s.mask), 0, config.k0, config.k1));
  }
  REQUIRE(stages[0].plan(context, state).empty());
  REQUIRE_FALSE(stages[0].IsDue(state));
  REQUIRE(stages[1].IsDue(state));

  const std::vector<PlannedRun> plan = stages[1].plan(context, state);
  REQUIRE(plan.size() == (40 + 2) * 2);
  std::set<Database::RunKey> keys;
  for (const PlannedRun& run : plan) {
    keys.insert(run.Key());
    // Common random numbers: a repetition has one seed whatever the mask.
    REQUIRE(run.seed == RunSeed(config.seed, "unit", run.repetition));
    REQUIRE(run.mask->frames == kFrames);
  }
  REQUIRE(keys.size() == plan.size());
  REQUIRE(RunSeed(config.seed, "unit", 0) != RunSeed(config.seed, "unit", 1));
  REQUIRE(RunSeed(config.seed, "unit", 0) != RunSeed(config.seed, "other", 0));
  REQUIRE(keys.count({RunKind::kBaseline, kNoMaskItem, 1}));
  REQUIRE(keys.count({RunKind::kBaseline, kFullMaskItem, 0}));
  REQUIRE(keys.count({RunKind::kSample, "39", 1}));
}

TEST_CASE("stages: the job loop labels the frames whose masking raises the score", "[stages]") {
  Database db(":memory:");
  const PreparedSequence p = MemorySequence(2);
  const FarmConfig config = SmallConfig();
  InProcessRuns runs;
  AdvanceSequence(db, {p, config}, PaperStages(), runs.Execute());

  const SequenceState state = LoadState(db, "unit");
  REQUIRE(state.sequence->stage == SequenceStage::kLabelled);
  const TemporalMask label = ParseMaskLine(state.label->mask);
  int agree = 0;
  for (int f = 0; f < kFrames; ++f) agree += label.At(f, 0) == (f >= 30 && f < 50 ? 1 : 0);
  INFO("label " << state.label->mask);
  REQUIRE(agree >= kFrames * 9 / 10);
  for (int f = 0; f < kFrames; ++f) REQUIRE(label.At(f, 1) == 0);  // class 1 only ever hurts
  // Candidates are runs of one class, the other classes unmasked.
  for (const CandidateRecord& c : state.candidates) {
    REQUIRE(static_cast<int>(c.column.size()) == kFrames);
    REQUIRE(std::count(c.column.begin(), c.column.end(), '1') == c.masked_frames);
  }
  const auto scores = state.ItemScores();
  const double label_score = scores.at({RunKind::kBaseline, kLabelItem});
  REQUIRE(label_score > scores.at({RunKind::kBaseline, kNoMaskItem}));
  REQUIRE(label_score > scores.at({RunKind::kBaseline, kFullMaskItem}));
  // Every planned run was done exactly once.
  REQUIRE(static_cast<long>(runs.keys.size()) == runs.done);
  REQUIRE(state.runs.size() == static_cast<size_t>(runs.done));
}

TEST_CASE("stages: a job killed after any number of runs resumes to the same records, redoing none", "[stages]") {
  const PreparedSequence p = MemorySequence(2);
  FarmConfig config = SmallConfig();
  // The paper's stages, and the default's (joint selection and refinement, which plan in rounds).
  config.method = GENERATE(as<std::string>{}, "paper", "refined");
  const StageList stages = AnnotationStages(config);
  Database reference(":memory:");
  InProcessRuns all;
  AdvanceSequence(reference, {p, config}, stages, all.Execute());
  const std::string expected = Recorded(reference);
  const long total = all.done;
  REQUIRE(total > (40 + 3) * 2);  // candidates ran too

  // Kills at the first run, inside each stage, at a stage's last run, and after the last run.
  for (long kill_at : {0L, 1L, 61L, 83L, 84L, 85L, total / 2, total - 3, total - 1, total}) {
    INFO("killed after " << kill_at << " of " << total << " runs");
    Database db(":memory:");
    InProcessRuns first;
    first.stop_after = kill_at;
    if (kill_at < total) {
      REQUIRE_THROWS_WITH(AdvanceSequence(db, {p, config}, stages, first.Execute()), "killed");
      REQUIRE(LoadState(db, "unit").sequence->stage != SequenceStage::kLabelled);
    } else {
      AdvanceSequence(db, {p, config}, stages, first.Execute());
    }
    InProcessRuns resumed;
    AdvanceSequence(db, {p, config}, stages, resumed.Execute());
    REQUIRE(Recorded(db) == expected);
    REQUIRE(first.done + resumed.done == total);
    for (const std::string& key : resumed.keys) REQUIRE(first.keys.count(key) == 0);
  }
}

TEST_CASE("stages: derived records are a function of the recorded runs only", "[stages]") {
  Database db(":memory:");
  const PreparedSequence p = MemorySequence(1);
  const FarmConfig config = SmallConfig();
  const StageList stages = PaperStages();
  InProcessRuns runs;
  runs.stop_after = (40 + 2) * 2;  // every sampling run, then a kill before the next stage's first
  REQUIRE_THROWS(AdvanceSequence(db, {p, config}, stages, runs.Execute()));
  SequenceState state = LoadState(db, "unit");
  REQUIRE(state.sequence->stage == SequenceStage::kCandidates);
  // Deriving again from the same runs, in another order, gives the same records.
  const DerivedRecords a = stages[1].derive({p, config}, state);
  std::reverse(state.runs.begin(), state.runs.end());
  const DerivedRecords b = stages[1].derive({p, config}, state);
  REQUIRE(a.candidates.size() == b.candidates.size());
  REQUIRE(a.candidates.size() == LoadState(db, "unit").candidates.size());
  for (size_t i = 0; i < a.candidates.size(); ++i) REQUIRE(a.candidates[i].column == b.candidates[i].column);
  REQUIRE(a.r_columns[0].r == b.r_columns[0].r);
  REQUIRE(stages[1].moves_to == SequenceStage::kCandidates);
  // Candidate runs apply their class only.
  for (const PlannedRun& run : stages[2].plan({p, config}, state)) {
    REQUIRE(run.kind == RunKind::kCandidate);
    REQUIRE(run.item.rfind("c0.", 0) == 0);
  }
}

TEST_CASE("stages: runs that could not be done stop the sequence, and a resumed job does them", "[stages]") {
  const PreparedSequence p = MemorySequence(1);
  const FarmConfig config = SmallConfig();
  Database reference(":memory:");
  InProcessRuns all;
  REQUIRE_FALSE(AdvanceSequence(reference, {p, config}, PaperStages(), all.Execute()));

  Database db(":memory:");
  InProcessRuns broken;
  broken.status = RunStatus::kError;
  const auto failure = AdvanceSequence(db, {p, config}, PaperStages(), broken.Execute());
  REQUIRE(failure);
  REQUIRE_THAT(*failure, Catch::Contains("84 of 84 runs of stage samples could not be done"));
  REQUIRE_THAT(*failure, Catch::Contains("slam: cannot open the list"));
  REQUIRE(LoadState(db, "unit").sequence->stage == SequenceStage::kSampling);
  REQUIRE(LoadState(db, "unit").sequence->failure == *failure);
  REQUIRE(LoadState(db, "unit").candidates.empty());

  InProcessRuns fixed;
  REQUIRE_FALSE(AdvanceSequence(db, {p, config}, PaperStages(), fixed.Execute()));
  REQUIRE(fixed.done == all.done);  // every error run was done again
  REQUIRE(LoadState(db, "unit").sequence->failure.empty());
  REQUIRE(Recorded(db) == Recorded(reference));
}

TEST_CASE("stages: more failed runs than max_failure_rate stop the sequence, fewer do not", "[stages]") {
  const PreparedSequence p = MemorySequence(1);
  FarmConfig config = SmallConfig();
  Database db(":memory:");
  InProcessRuns crashing;
  crashing.status = RunStatus::kCrashed;
  const auto failure = AdvanceSequence(db, {p, config}, PaperStages(), crashing.Execute());
  REQUIRE(failure);
  REQUIRE_THAT(*failure, Catch::Contains("84 of 84 runs of stage samples did not end ok"));
  // Crashes are final scores: resuming does not run them again, and fails the same way.
  InProcessRuns again;
  REQUIRE(AdvanceSequence(db, {p, config}, PaperStages(), again.Execute()) == failure);
  REQUIRE(again.done == 0);

  config.max_failure_rate = 1.0;  // all may fail: but a baseline that never ran still stops it
  Database tolerant(":memory:");
  InProcessRuns crashing_too;
  crashing_too.status = RunStatus::kCrashed;
  const auto baseline = AdvanceSequence(tolerant, {p, config}, PaperStages(), crashing_too.Execute());
  REQUIRE(baseline);
  REQUIRE_THAT(*baseline, Catch::Contains("never ran ok"));

  config.max_failure_rate = 0.5;  // 28 of 84 runs crash: scored 0, and the sequence is labelled
  Database some(":memory:");
  InProcessRuns some_crash;
  some_crash.status = RunStatus::kCrashed;
  some_crash.only_every_third_sample = true;
  REQUIRE_FALSE(AdvanceSequence(some, {p, config}, PaperStages(), some_crash.Execute()));
  REQUIRE(LoadState(some, "unit").sequence->stage == SequenceStage::kLabelled);
}

TEST_CASE("stages: a label that loses the SLAM is a result, and only never and always masking lost is no evidence", "[stages]") {
  const PreparedSequence p = MemorySequence(1);
  FarmConfig config = SmallConfig();
  config.method = "paper";
  config.eval_runs = 1;
  {
    InProcessRuns runs;
    runs.label_lost = true;
    const SequenceState state = Annotated(p, config, runs);
    REQUIRE(state.sequence->stage == SequenceStage::kLabelled);
    REQUIRE(state.ItemScores().at({RunKind::kBaseline, kLabelItem}) == 0.0);
  }
  {
    Database db(":memory:");
    InProcessRuns runs;
    runs.status = RunStatus::kLost;
    const auto failure = AdvanceSequence(db, {p, config}, AnnotationStages(config), runs.Execute());
    REQUIRE(failure);
    REQUIRE_THAT(*failure, Catch::Contains("no evidence to label on"));
    REQUIRE(LoadState(db, "unit").sequence->stage == SequenceStage::kSampling);
  }
}

TEST_CASE("stages: the held-out evaluation runs label, baselines and oracle on seeds nothing else used", "[stages]") {
  Database db(":memory:");
  PreparedSequence p = MemorySequence(2);
  p.oracle = TemporalMask(kFrames, 2, 0);
  for (int f = 30; f < 50; ++f) p.oracle->Set(f, 0, 1);
  FarmConfig config = SmallConfig();
  config.eval_runs = 3;
  InProcessRuns runs;
  REQUIRE_FALSE(AdvanceSequence(db, {p, config}, PaperStages(), runs.Execute()));
  const SequenceState state = LoadState(db, "unit");
  std::set<unsigned long long> selection_seeds, held_out_seeds;
  std::map<std::string, int> held_out_items;
  for (const RunRecord& r : state.runs) {
    if (r.kind == RunKind::kHeldOut) {
      held_out_seeds.insert(r.seed);
      ++held_out_items[r.item];
    } else {
      selection_seeds.insert(r.seed);
    }
  }
  REQUIRE(selection_seeds.size() == 2);
  REQUIRE(held_out_seeds.size() == 3);
  for (auto seed : held_out_seeds) REQUIRE(selection_seeds.count(seed) == 0);
  REQUIRE(held_out_items == std::map<std::string, int>{{"full_mask", 3}, {"label", 3}, {"no_mask", 3}, {"oracle", 3}});
  // The oracle is the best mask of this scoring rule, and the label reaches it on held-out seeds.
  const auto scores = state.ItemScores();
  REQUIRE(scores.at({RunKind::kHeldOut, kOracleItem}) >= scores.at({RunKind::kHeldOut, kLabelItem}) - 0.03);
}

TEST_CASE("stages: classes decided jointly find a mask the paper's per-class selection cannot", "[stages]") {
  const PreparedSequence p = MemorySequence(2);
  FarmConfig config = SmallConfig();
  config.eval_runs = 1;
  auto annotate = [&](const std::string& method, InProcessRuns& runs) {
    config.method = method;
    const SequenceState state = Annotated(p, config, runs);
    REQUIRE(state.sequence->stage == SequenceStage::kLabelled);
    return std::make_pair(ParseMaskLine(state.label->mask),
                          state.ItemScores().at({RunKind::kHeldOut, kLabelItem}));
  };
  InProcessRuns paper_runs, joint_runs;
  paper_runs.coupled = joint_runs.coupled = true;
  const auto [paper, paper_score] = annotate("paper", paper_runs);
  const auto [joint, joint_score] = annotate("joint", joint_runs);
  auto masked = [](const TemporalMask& m, int cls, int from, int to) {
    int n = 0;
    for (int f = from; f < to; ++f) n += m.At(f, cls);
    return n;
  };
  INFO("paper " << FormatMaskLine(paper) << "\njoint " << FormatMaskLine(joint));
  // Class 0 has the stronger evidence: decided first, with class 1 unmasked, as the paper does.
  for (int f = 0; f < kFrames; ++f) REQUIRE(joint.At(f, 0) == paper.At(f, 0));
  REQUIRE(masked(paper, 0, 30, 50) >= 8);
  REQUIRE(masked(paper, 0, 0, kFrames) == masked(paper, 0, 30, 50));
  // Class 1 only pays where class 0 is masked: the paper, evaluating it with class 0 unmasked,
  // never masks it; the joint decision does, and scores better on held-out seeds.
  REQUIRE(masked(paper, 1, 0, kFrames) == 0);
  REQUIRE(masked(joint, 1, 30, 50) >= 5);
  REQUIRE(joint_score > paper_score + 0.01);
  // The same runs are spent: one round per class, each class's candidates once.
  REQUIRE(joint_runs.done == paper_runs.done);
}

TEST_CASE("stages: a joint candidate run is named by its mask, so a decision on another path takes no mask's score for another's", "[stages]") {
  // The second class's candidates run with the first class's winner applied. A maskfarm whose
  // rules pick another winner there (here: other scores for the first class's candidates) must
  // plan the second class's candidates again, with that winner, not read the recorded ones.
  const PreparedSequence p = MemorySequence(2);
  FarmConfig config = SmallConfig();
  config.method = "joint";
  InProcessRuns runs;
  runs.coupled = true;
  const SequenceState done = Annotated(p, config, runs);
  const StageList stages = AnnotationStages(config);
  const Stage& joint = StageNamed(stages, "candidates");

  OneMaskPerItem items;  // over both plans
  auto planned = [&](const SequenceState& state) {
    const std::vector<PlannedRun> plan = joint.plan({p, config}, state);
    items.Check(plan);
    return plan;
  };
  planned(done);
  // Class 0 is decided first (KnownScore's stronger evidence). Another of its candidates wins.
  const auto& candidates = done.candidates;
  const auto won = std::find_if(candidates.begin(), candidates.end(), [&](const CandidateRecord& c) {
    return c.class_index == 0 && c.index == done.label->chosen_candidates[0];
  });
  REQUIRE(won != candidates.end());
  const auto other = std::find_if(candidates.begin(), candidates.end(), [&](const CandidateRecord& c) {
    return c.class_index == 0 && c.column != won->column;
  });
  REQUIRE(other != candidates.end());
  SequenceState changed = done;
  const std::string other_prefix = CandidateItem(0, other->index) + ".";
  for (RunRecord& r : changed.runs) {
    if (r.kind == RunKind::kCandidate && r.item.rfind("c0.", 0) == 0) r.score = r.item.rfind(other_prefix, 0) == 0 ? 2.0 : 0.0;
  }
  const std::set<Database::RunKey> recorded = done.RunKeys();
  long fresh = 0;
  for (const PlannedRun& run : planned(changed)) {
    if (run.item.rfind("c1.", 0) != 0) continue;
    for (int f = 0; f < kFrames; ++f) REQUIRE(run.mask->At(f, 0) == (other->column[static_cast<size_t>(f)] == '1'));
    fresh += recorded.count(run.Key()) == 0;
  }
  REQUIRE(fresh > 0);  // the second class's candidates, with the new winner, are to be run
}

TEST_CASE("stages: refinement stays inside E(l, k0, k1), within its budget, and reaches the known optimum", "[stages]") {
  const PreparedSequence p = MemorySequence(2);
  FarmConfig config = SmallConfig();
  config.method = "refined";
  for (const int budget : {0, 30, 240}) {
    config.refine_budget = budget;
    Database db(":memory:");
    InProcessRuns runs;
    const StageList stages = AnnotationStages(config);
    REQUIRE_FALSE(AdvanceSequence(db, {p, config}, stages, runs.Execute()));
    const SequenceState state = LoadState(db, "unit");
    long refinement_runs = 0;
    for (const RunRecord& r : state.runs) refinement_runs += r.kind == RunKind::kRefinement;
    INFO("budget " << budget << ": " << refinement_runs << " refinement runs, label " << state.label->mask);
    REQUIRE(refinement_runs <= std::max(budget, 0));
    // Every mask the refinement planned, and the label, are in E(l, k0, k1)^p.
    for (const Stage& stage : stages) {
      if (stage.name != "refine") continue;
      for (const PlannedRun& run : stage.plan({p, config}, state)) {
        for (int c = 0; c < 2; ++c) REQUIRE(ColumnRespectsRuns(*run.mask, c, config.k0, config.k1));
      }
    }
    const TemporalMask label = ParseMaskLine(state.label->mask);
    for (int c = 0; c < 2; ++c) REQUIRE(ColumnRespectsRuns(label, c, config.k0, config.k1));
    REQUIRE(ParseMaskLine(state.label->selected_mask).frames == kFrames);  // the selection's, kept
    if (budget == 0) REQUIRE(state.label->selected_mask == state.label->mask);
    if (budget == 240) {
      // With room to search, the label is the scoring rule's optimum: class 0 on [30, 50).
      for (int f = 0; f < kFrames; ++f) REQUIRE(label.At(f, 0) == (f >= 30 && f < 50 ? 1 : 0));
    }
  }
}

TEST_CASE("stages: refinement leaves out frames where masking makes no difference, but does not cut a masked run in two for them", "[stages]") {
  const PreparedSequence p = MemorySequence(2);
  const FarmConfig config = RefinedConfig(400);
  InProcessRuns runs;
  runs.indifferent_frames = true;
  const SequenceState state = Annotated(p, config, runs);
  const TemporalMask label = ParseMaskLine(state.label->mask);
  INFO("selected " << state.label->selected_mask << "\nlabel " << state.label->mask);
  // One masked run, [28, 60): the indifferent frames at its start are left out, those inside it
  // (36-46, longer than k0) are not.
  for (int f = 0; f < kFrames; ++f) REQUIRE(label.At(f, 0) == (f >= 28 && f < 60 ? 1 : 0));
  for (int f = 0; f < kFrames; ++f) REQUIRE(label.At(f, 1) == 0);
}

TEST_CASE("stages: a refinement run is named by its mask, so a search on another path takes no mask's score for another's", "[stages]") {
  // A search that walks another path through the same runs is what a maskfarm with other rules
  // (another tie rule, other moves) does when it resumes a file: here, the search started from
  // another label.
  const PreparedSequence p = MemorySequence(2);
  const FarmConfig config = RefinedConfig(240);
  InProcessRuns runs;
  const SequenceState done = Annotated(p, config, runs);
  const StageList stages = AnnotationStages(config);
  REQUIRE(done.label->mask != done.label->selected_mask);
  const Stage& refine = StageNamed(stages, "refine");

  OneMaskPerItem checked;  // over every plan below
  auto planned = [&](const SequenceState& state) {
    std::set<std::string> items;
    const std::vector<PlannedRun> plan = refine.plan({p, config}, state);
    checked.Check(plan);
    for (const PlannedRun& run : plan) {
      REQUIRE(run.kind == RunKind::kRefinement);
      items.insert(run.item);
    }
    return items;
  };
  SequenceState fresh = done;  // no refinement run recorded yet
  fresh.runs.erase(std::remove_if(fresh.runs.begin(), fresh.runs.end(),
                                  [](const RunRecord& r) { return r.kind == RunKind::kRefinement; }),
                   fresh.runs.end());
  fresh.label->mask = fresh.label->selected_mask;
  const std::set<std::string> from_selected = planned(fresh);
  fresh.label->mask = done.label->mask;
  const std::set<std::string> from_label = planned(fresh);
  // The first round scores the label it starts from and the two class-constant masks.
  REQUIRE(from_selected.size() == 3);
  REQUIRE(from_label.size() == 3);
  const std::string label_item = MaskItem(ParseMaskLine(done.label->mask));
  REQUIRE(from_label.count(label_item) == 1);
  REQUIRE(from_selected.count(label_item) == 0);
  // With the first search's runs recorded, a search from its result finds that label's own runs
  // (the first search scored it as a move) and goes on past its first round.
  SequenceState resumed = done;
  resumed.label->mask = done.label->mask;
  const std::set<Database::RunKey> recorded = done.RunKeys();
  for (int r = 0; r < config.runs; ++r) {
    REQUIRE(recorded.count({RunKind::kRefinement, label_item, r}) == 1);
  }
  REQUIRE(refine.plan({p, config}, resumed).size() > static_cast<size_t>(config.runs));
}

TEST_CASE("stages: refinement takes never or always masking when it beats the selected label past the noise gate", "[stages]") {
  // Masking everything is best by far, and no move from the selected label leads there: each
  // step towards it (masking class 1, or class 0 outside [30, 50)) costs a little. The search
  // starts from it (docs/method.md, step 1). The same comparison at the end (step 5) is for the
  // drift of the tie steps, which this scoring rule does not make.
  const PreparedSequence p = MemorySequence(2);
  const FarmConfig config = RefinedConfig(240);
  for (const double bonus : {0.0, 1.0}) {
    InProcessRuns runs;
    runs.bonus_mask = TemporalMask(kFrames, 2, 1);
    runs.bonus = bonus;
    const SequenceState state = Annotated(p, config, runs);
    const auto scores = state.ItemScores();
    const double always = scores.at({RunKind::kBaseline, kFullMaskItem});
    INFO("bonus " << bonus << ": always " << always << ", label " << state.label->mask);
    const TemporalMask label = ParseMaskLine(state.label->mask);
    if (bonus == 0.0) {
      for (int f = 0; f < kFrames; ++f) REQUIRE(label.At(f, 0) == (f >= 30 && f < 50 ? 1 : 0));
    } else {
      REQUIRE(label == TemporalMask(kFrames, 2, 1));
      REQUIRE(state.label->selected_mask != state.label->mask);
      REQUIRE(scores.at({RunKind::kBaseline, kLabelItem}) == always);
    }
  }
}

TEST_CASE("stages: refinement starts from a class masked throughout when that beats the selected label past the noise gate", "[stages]") {
  // Class 1 masked on every frame and class 0 on none is best by far. The selection finds class
  // 0's frames [30, 50), and from there it takes two moves, the first of which costs 0.5 (class
  // 0's run removed), so only a search that scores the class-constant masks can get there.
  const PreparedSequence p = MemorySequence(2);
  const FarmConfig config = RefinedConfig(240);
  const TemporalMask class_zero_only = OneClassMasked(0), class_one_only = OneClassMasked(1);
  for (const double bonus : {0.0, 1.0}) {
    InProcessRuns runs;
    runs.bonus_mask = class_one_only;
    runs.bonus = bonus;
    const SequenceState state = Annotated(p, config, runs);
    INFO("bonus " << bonus << ": selected " << state.label->selected_mask << ", label " << state.label->mask);
    const TemporalMask label = ParseMaskLine(state.label->mask);
    // Both class-constant masks of two classes were scored on the selection seeds, either way.
    for (const TemporalMask& constant : {class_zero_only, class_one_only}) {
      REQUIRE(runs.keys.count("refine/" + MaskItem(constant) + "/0") == 1);
    }
    if (bonus == 0.0) {
      for (int f = 0; f < kFrames; ++f) REQUIRE(label.At(f, 0) == (f >= 30 && f < 50 ? 1 : 0));
    } else {
      REQUIRE(label == class_one_only);
      REQUIRE(ParseMaskLine(state.label->selected_mask).At(40, 0) == 1);
    }
  }
}

TEST_CASE("stages: a labelled sequence runs nothing more", "[stages]") {
  Database db(":memory:");
  const PreparedSequence p = MemorySequence(1);
  const FarmConfig config = SmallConfig();
  InProcessRuns runs;
  REQUIRE_FALSE(AdvanceSequence(db, {p, config}, PaperStages(), runs.Execute()));
  const std::string before = Recorded(db);
  InProcessRuns again;
  AdvanceSequence(db, {p, config}, PaperStages(), again.Execute());
  REQUIRE(again.done == 0);
  REQUIRE(Recorded(db) == before);
}
