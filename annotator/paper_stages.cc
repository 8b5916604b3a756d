// The stages of the paper's annotation (Sec. 3.2), in the order they run.
#include "aggregator/candidates.h"
#include "aggregator/normalized_r.h"
#include "aggregator/r_matrix.h"
#include "aggregator/selection.h"
#include "annotator/sequence_noise.h"
#include "annotator/stage.h"
#include "sampler/mask_sampler.h"

#include <filesystem>
#include <map>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

AggregationOptions Aggregation(const FarmConfig& config, const SequenceState& state) {
  AggregationOptions a;
  a.noise = SequenceNoise(config, state);
  a.thresholds = config.thresholds;
  return a;
}

std::shared_ptr<const TemporalMask> SharedMask(TemporalMask mask) {
  return std::make_shared<const TemporalMask>(std::move(mask));
}

std::vector<PlannedRun> NoRuns(const StageContext&, const SequenceState&) { return {}; }

DerivedRecords NothingDerived(const StageContext&, const SequenceState&) { return {}; }

// --- start: the sequence and its sampled masks --------------------------------------------

SequenceRecord NewSequenceRecord(const StageContext& context) {
  const Sequence& sequence = context.prepared.sequence;
  SequenceRecord record;
  record.name = sequence.name;
  // Relative paths: the database stays valid where the data is mounted elsewhere.
  const fs::path root = fs::absolute(sequence.root).lexically_normal();
  record.root = root.lexically_relative(context.prepared.dataset_root).string();
  record.dataset_root = context.prepared.dataset_root;
  record.layout = LayoutName(sequence.layout);
  record.frames = sequence.Frames();
  for (const SequenceFrame& frame : sequence.frames) record.list_lines.push_back(frame.line);
  record.classes = sequence.classes;
  record.stamps = sequence.Stamps();
  for (const auto& image : context.prepared.recorded_images) {
    record.images.push_back(fs::absolute(image).lexically_normal().lexically_relative(root).string());
  }
  record.config_json = context.config.ToJson().dump();
  record.config_hash = context.config.Hash();
  record.data_hash = context.prepared.data_hash;
  return record;
}

DerivedRecords StartSequence(const StageContext& context, const SequenceState&) {
  const FarmConfig& config = context.config;
  SamplerOptions sampler;
  sampler.space = {context.Frames(), config.k0, config.k1};
  sampler.classes = context.Classes();
  sampler.seed = config.seed;
  const auto masks = MaskSampler(sampler).SampleRange(context.Name(), 0,
                                                      static_cast<uint64_t>(config.samples));
  DerivedRecords derived;
  derived.sequence = NewSequenceRecord(context);
  for (size_t i = 0; i < masks.size(); ++i) {
    derived.samples.push_back({context.Name(), static_cast<int>(i), FormatMaskLine(masks[i])});
  }
  return derived;
}

// --- samples: baseline and sample runs, then R and the threshold candidates ----------------

std::vector<PlannedRun> PlanSamples(const StageContext& context, const SequenceState& state) {
  std::vector<PlannedRun> runs;
  const int frames = context.Frames(), classes = context.Classes();
  AddRepetitions(context, RunKind::kBaseline, kNoMaskItem,
                 SharedMask(TemporalMask(frames, classes, 0)), runs);
  AddRepetitions(context, RunKind::kBaseline, kFullMaskItem,
                 SharedMask(TemporalMask(frames, classes, 1)), runs);
  for (const SampleRecord& s : state.samples) {
    AddRepetitions(context, RunKind::kSample, std::to_string(s.index),
                   SharedMask(ParseMaskLine(s.mask)), runs);
  }
  return runs;
}

std::vector<RColumnRecord> RColumnRecords(const std::string& sequence, const Eigen::MatrixXd& r,
                                          const NormalizedR& normalized) {
  std::vector<RColumnRecord> columns;
  for (int c = 0; c < static_cast<int>(r.cols()); ++c) {
    RColumnRecord column;
    column.sequence = sequence;
    column.class_index = c;
    column.r.assign(r.col(c).data(), r.col(c).data() + r.rows());
    column.normalized.assign(normalized.values.col(c).data(),
                             normalized.values.col(c).data() + r.rows());
    column.informative = normalized.informative[static_cast<size_t>(c)];
    columns.push_back(std::move(column));
  }
  return columns;
}

std::vector<CandidateRecord> CandidateRecords(const std::string& sequence,
                                              const std::vector<Candidate>& candidates) {
  std::vector<CandidateRecord> records;
  std::map<int, int> next_index;
  for (const Candidate& c : candidates) {
    CandidateRecord record;
    record.sequence = sequence;
    record.class_index = c.class_index;
    record.index = next_index[c.class_index]++;
    record.thresholds = c.thresholds;
    for (uint8_t b : c.column) record.column += b ? '1' : '0';
    record.masked_frames = c.masked_frames;
    record.fallback = c.fallback;
    records.push_back(std::move(record));
  }
  return records;
}

DerivedRecords BuildCandidatesFromR(const StageContext& context, const SequenceState& state) {
  std::vector<TemporalMask> masks;
  std::vector<std::string> items;
  for (const SampleRecord& s : state.samples) {
    masks.push_back(ParseMaskLine(s.mask));
    items.push_back(std::to_string(s.index));
  }
  const std::vector<double> values = state.MedianScores(RunKind::kSample, items);
  const FarmConfig& config = context.config;
  const AggregationOptions aggregation = Aggregation(config, state);
  const Eigen::MatrixXd r = ComputeR(masks, values, aggregation.noise);
  const NormalizedR normalized = NormalizeColumns(r);
  const MinRuns min_runs = config.label_min_runs ? MinRuns{config.k0, config.k1} : MinRuns{};
  DerivedRecords derived;
  derived.r_columns = RColumnRecords(context.Name(), r, normalized);
  derived.candidates = CandidateRecords(
      context.Name(), BuildCandidates(normalized, aggregation.thresholds, min_runs));
  return derived;
}

// --- candidates: every class's candidates (the others unmasked), then the label ------------

std::vector<PlannedRun> PlanCandidates(const StageContext& context, const SequenceState& state) {
  std::vector<PlannedRun> runs;
  for (const CandidateRecord& c : state.candidates) {
    TemporalMask mask(context.Frames(), context.Classes(), 0);
    SetColumnFromText(mask, c.class_index, c.column);
    AddRepetitions(context, RunKind::kCandidate, CandidateItem(c.class_index, c.index),
                   SharedMask(std::move(mask)), runs);
  }
  return runs;
}

Candidate FromRecord(const CandidateRecord& r) {
  Candidate c;
  c.class_index = r.class_index;
  c.thresholds = r.thresholds;
  for (char b : r.column) c.column.push_back(b == '1');
  c.masked_frames = r.masked_frames;
  c.fallback = r.fallback;
  return c;
}

DerivedRecords SelectLabel(const StageContext& context, const SequenceState& state) {
  std::vector<Candidate> candidates;
  std::vector<std::string> items;
  for (const CandidateRecord& r : state.candidates) {
    candidates.push_back(FromRecord(r));
    items.push_back(CandidateItem(r.class_index, r.index));
  }
  const std::vector<double> values = state.MedianScores(RunKind::kCandidate, items);
  const auto winners = SelectPerClass(candidates, values, Aggregation(context.config, state).noise);
  DerivedRecords derived;
  LabelRecord& label = derived.label.emplace();
  label.sequence = context.Name();
  label.mask = FormatMaskLine(
      ConcatenateLabel(candidates, winners, context.Frames(), context.Classes()));
  for (const ClassSelection& w : winners) {
    label.chosen_candidates.push_back(state.candidates[w.candidate].index);
    label.chosen_scores.push_back(w.score);
  }
  label.lambda = context.prepared.lambda;
  return derived;
}

// --- label: the label as a whole, run as the baselines are ---------------------------------
// The comparison of the paper's Table 1 (with several classes the concatenated label is a mask
// no candidate run has tried).

std::vector<PlannedRun> PlanLabel(const StageContext& context, const SequenceState& state) {
  std::vector<PlannedRun> runs;
  AddRepetitions(context, RunKind::kBaseline, kLabelItem,
                 SharedMask(ParseMaskLine(state.label->mask)), runs);
  return runs;
}

}  // namespace

StageList PaperStages() {
  return {
      {"start", std::nullopt, SequenceStage::kSampling, NoRuns, StartSequence},
      {"samples", SequenceStage::kSampling, SequenceStage::kCandidates, PlanSamples,
       BuildCandidatesFromR},
      {"candidates", SequenceStage::kCandidates, SequenceStage::kEvaluating, PlanCandidates,
       SelectLabel},
      {"label", SequenceStage::kEvaluating, SequenceStage::kHeldOut, PlanLabel, NothingDerived},
      HeldOutStage(),
  };
}

StageList AnnotationStages(const FarmConfig& config) {
  if (config.method == "paper") return PaperStages();
  StageList stages;
  for (Stage& stage : PaperStages()) {
    if (stage.recorded_as != SequenceStage::kCandidates) {
      stages.push_back(std::move(stage));
      continue;
    }
    stages.push_back(JointCandidateStage());
    if (config.method == "refined") {
      stages.back().moves_to = SequenceStage::kRefining;
      stages.push_back(RefinementStage());
    }
  }
  return stages;
}

}  // namespace maskfarm
