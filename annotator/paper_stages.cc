// The stages of the paper's annotation (Sec. 3.2), in the order they run.
#include "aggregator/candidates.h"
#include "aggregator/normalized_r.h"
#include "aggregator/r_matrix.h"
#include "aggregator/selection.h"
#include "annotator/stage.h"
#include "sampler/mask_sampler.h"

#include <map>

namespace maskfarm {

namespace {

AggregationOptions Aggregation(const FarmConfig& config) {
  AggregationOptions a;
  a.noise = {config.sigma_a, config.sigma_r};
  a.thresholds = config.thresholds;
  return a;
}

std::shared_ptr<const TemporalMask> SharedMask(TemporalMask mask) {
  return std::make_shared<const TemporalMask>(std::move(mask));
}

// Records the sequence and its sampled masks.
class StartStage : public Stage {
 public:
  StartStage() : Stage("start", std::nullopt) {}
  std::vector<PlannedRun> Plan(const StageContext&, const SequenceState&) const override {
    return {};
  }

  DerivedRecords Derive(const StageContext& context, const SequenceState&) const override {
    const Sequence& sequence = context.prepared.sequence;
    const FarmConfig& config = context.config;
    SamplerOptions sampler_options;
    sampler_options.space = {sequence.Frames(), config.k0, config.k1};
    sampler_options.classes = sequence.Classes();
    sampler_options.seed = config.seed;
    const auto masks = MaskSampler(sampler_options)
                           .SampleRange(sequence.name, 0, static_cast<uint64_t>(config.samples));
    DerivedRecords derived;
    SequenceRecord& record = derived.sequence.emplace();
    record.name = sequence.name;
    record.root = sequence.root;
    record.layout = LayoutName(sequence.layout);
    record.frames = sequence.Frames();
    record.classes = sequence.classes;
    record.stamps = sequence.Stamps();
    for (const auto& f : sequence.frames) record.images.push_back(f.image);
    record.config_json = config.ToJson().dump();
    record.config_hash = config.Hash();
    record.data_hash = context.prepared.data_hash;
    for (size_t i = 0; i < masks.size(); ++i) {
      derived.samples.push_back({sequence.name, static_cast<int>(i), FormatMaskLine(masks[i])});
    }
    derived.next = SequenceStage::kSampling;
    return derived;
  }
};

// Runs the baselines and the samples; then R, its normalisation and the threshold candidates.
class SamplingStage : public Stage {
 public:
  SamplingStage() : Stage("samples", SequenceStage::kSampling) {}

  std::vector<PlannedRun> Plan(const StageContext& context,
                               const SequenceState& state) const override {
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

  DerivedRecords Derive(const StageContext& context, const SequenceState& state) const override {
    const auto scores = state.ItemScores();
    std::vector<TemporalMask> masks;
    std::vector<double> values;
    for (const SampleRecord& s : state.samples) {
      masks.push_back(ParseMaskLine(s.mask));
      values.push_back(scores.at({RunKind::kSample, std::to_string(s.index)}));
    }
    const AggregationOptions aggregation = Aggregation(context.config);
    const Eigen::MatrixXd r = ComputeR(masks, values, aggregation.noise);
    const NormalizedR normalized = NormalizeColumns(r);
    const MinRuns min_runs =
        context.config.label_min_runs ? MinRuns{context.config.k0, context.config.k1} : MinRuns{};
    DerivedRecords derived;
    derived.r_columns = RColumns(context.Name(), r, normalized);
    derived.candidates = CandidateRecords(
        context.Name(), BuildCandidates(normalized, aggregation.thresholds, min_runs));
    derived.next = SequenceStage::kCandidates;
    return derived;
  }

 private:
  static std::vector<RColumnRecord> RColumns(const std::string& name, const Eigen::MatrixXd& r,
                                             const NormalizedR& normalized) {
    std::vector<RColumnRecord> columns;
    for (int c = 0; c < static_cast<int>(r.cols()); ++c) {
      RColumnRecord column;
      column.sequence = name;
      column.class_index = c;
      column.r.assign(r.col(c).data(), r.col(c).data() + r.rows());
      column.normalized.assign(normalized.values.col(c).data(),
                               normalized.values.col(c).data() + r.rows());
      column.informative = normalized.informative[static_cast<size_t>(c)];
      columns.push_back(std::move(column));
    }
    return columns;
  }

  static std::vector<CandidateRecord> CandidateRecords(const std::string& name,
                                                       const std::vector<Candidate>& candidates) {
    std::vector<CandidateRecord> records;
    std::map<int, int> next_index;
    for (const Candidate& c : candidates) {
      CandidateRecord record;
      record.sequence = name;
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
};

// Runs every class's candidates (the other classes unmasked, as the paper does); then selects one
// per class and concatenates the label.
class CandidateStage : public Stage {
 public:
  CandidateStage() : Stage("candidates", SequenceStage::kCandidates) {}

  std::vector<PlannedRun> Plan(const StageContext& context,
                               const SequenceState& state) const override {
    std::vector<PlannedRun> runs;
    for (const CandidateRecord& c : state.candidates) {
      TemporalMask mask(context.Frames(), context.Classes(), 0);
      for (int f = 0; f < mask.frames; ++f)
        mask.Set(f, c.class_index, c.column[static_cast<size_t>(f)] == '1');
      AddRepetitions(context, RunKind::kCandidate, CandidateItem(c.class_index, c.index),
                     SharedMask(std::move(mask)), runs);
    }
    return runs;
  }

  DerivedRecords Derive(const StageContext& context, const SequenceState& state) const override {
    const auto scores = state.ItemScores();
    std::vector<Candidate> candidates;
    std::vector<double> values;
    for (const CandidateRecord& r : state.candidates) {
      Candidate c;
      c.class_index = r.class_index;
      c.thresholds = r.thresholds;
      for (char b : r.column) c.column.push_back(b == '1');
      c.masked_frames = r.masked_frames;
      c.fallback = r.fallback;
      candidates.push_back(std::move(c));
      values.push_back(scores.at({RunKind::kCandidate, CandidateItem(r.class_index, r.index)}));
    }
    const auto winners = SelectPerClass(candidates, values, Aggregation(context.config).noise);
    DerivedRecords derived;
    LabelRecord& label = derived.label.emplace();
    label.sequence = context.Name();
    label.mask =
        FormatMaskLine(ConcatenateLabel(candidates, winners, context.Frames(), context.Classes()));
    for (const ClassSelection& w : winners) {
      label.chosen_candidates.push_back(state.candidates[w.candidate].index);
      label.chosen_scores.push_back(w.score);
    }
    label.lambda = context.prepared.lambda;
    derived.next = SequenceStage::kEvaluating;
    return derived;
  }
};

// The label as a whole, run as the baselines are: the comparison of the paper's Table 1 (with
// several classes the concatenated label is a mask no candidate run has tried).
class LabelStage : public Stage {
 public:
  LabelStage() : Stage("label", SequenceStage::kEvaluating) {}

  std::vector<PlannedRun> Plan(const StageContext& context,
                               const SequenceState& state) const override {
    std::vector<PlannedRun> runs;
    AddRepetitions(context, RunKind::kBaseline, kLabelItem,
                   SharedMask(ParseMaskLine(state.label->mask)), runs);
    return runs;
  }

  DerivedRecords Derive(const StageContext&, const SequenceState&) const override {
    DerivedRecords derived;
    derived.next = SequenceStage::kLabelled;
    return derived;
  }
};

}  // namespace

StageList PaperStages() {
  StageList stages;
  stages.push_back(std::make_unique<StartStage>());
  stages.push_back(std::make_unique<SamplingStage>());
  stages.push_back(std::make_unique<CandidateStage>());
  stages.push_back(std::make_unique<LabelStage>());
  return stages;
}

}  // namespace maskfarm
