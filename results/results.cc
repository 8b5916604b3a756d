#include "results/results.h"

#include "annotator/farm_config.h"
#include "annotator/planned_run.h"
#include "annotator/sequence_noise.h"
#include "core/statistics.h"
#include "core/temporal_mask.h"

#include "dataset/sequence.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

ItemSummary Summarise(const std::vector<const RunRecord*>& runs) {
  ItemSummary s;
  std::vector<double> usm, ate, tr;
  for (const RunRecord* r : runs) {
    ++s.runs;
    if (r->status != RunStatus::kOk) ++s.failures;
    usm.push_back(r->score);
    tr.push_back(r->tracking_rate);
    if (r->ate_rmse) ate.push_back(*r->ate_rmse);
  }
  if (!runs.empty()) {
    s.usm = Median(usm);
    s.tracking_rate = Median(tr);
    s.usm_min = *std::min_element(usm.begin(), usm.end());
    s.usm_max = *std::max_element(usm.begin(), usm.end());
  }
  if (!ate.empty()) s.ate_rmse = Median(ate);
  return s;
}

// Which stage a run belongs to, for the runs spent per stage.
std::string StageOf(const RunRecord& run) {
  switch (run.kind) {
    case RunKind::kSample: return "samples";
    case RunKind::kCandidate: return "candidates";
    case RunKind::kHeldOut: return "heldout";
    case RunKind::kRefinement: return "refine";
    case RunKind::kBaseline: return run.item == kLabelItem ? "label" : "samples";
  }
  return "?";
}

// The oracle of a synthetic sequence (its oracle.txt beside the frames), or nothing.
std::optional<TemporalMask> OracleOf(const SequenceRecord& s, const fs::path& root) {
  const fs::path path = root / "oracle.txt";
  if (!fs::exists(path)) return std::nullopt;
  try {
    return ReadOracleFile(path.string(), s.classes, s.frames);
  } catch (const std::runtime_error& e) {
    std::cerr << "maskfarm: " << e.what() << " (oracle not shown)\n";
    return std::nullopt;
  }
}

}  // namespace

double FrameAgreement(const TemporalMask& a, const TemporalMask& b) {
  if (a.bits.size() != b.bits.size() || a.bits.empty()) return 0.0;
  size_t same = 0;
  for (size_t i = 0; i < a.bits.size(); ++i) same += a.bits[i] == b.bits[i];
  return static_cast<double>(same) / static_cast<double>(a.bits.size());
}

SequenceResults LoadResults(const Database& db, const SequenceRecord& sequence,
                            const std::string& dataset_root) {
  SequenceResults r;
  r.sequence = sequence;
  // Paths written before relative records were absolute; operator/ keeps those as they are.
  // Where the sequence's dataset is: as the caller says, else as recorded with it, else (files
  // before version 3) the last dataset the database saw.
  const fs::path base = !dataset_root.empty()          ? fs::path(dataset_root)
                        : !sequence.dataset_root.empty() ? fs::path(sequence.dataset_root)
                                                         : fs::path(db.FindMeta("dataset_root").value_or(""));
  const fs::path root = (base / sequence.root).lexically_normal();
  r.root = root.string();
  for (const std::string& image : sequence.images) r.images.push_back((root / image).lexically_normal().string());
  r.label = db.FindLabel(sequence.name);
  r.r = db.RColumns(sequence.name);
  r.candidates = db.Candidates(sequence.name);
  const auto runs = db.Runs(sequence.name);
  std::map<std::string, std::vector<const RunRecord*>> baselines, held_out;
  for (const RunRecord& run : runs) {
    ++r.runs_done;
    r.run_seconds += run.seconds;
    ++r.stage_runs[StageOf(run)];
    if (run.status != RunStatus::kOk) ++r.failures;
    if (run.kind == RunKind::kBaseline) baselines[run.item].push_back(&run);
    if (run.kind == RunKind::kHeldOut) held_out[run.item].push_back(&run);
  }
  r.no_mask = {Summarise(baselines[kNoMaskItem]), Summarise(held_out[kNoMaskItem])};
  r.full_mask = {Summarise(baselines[kFullMaskItem]), Summarise(held_out[kFullMaskItem])};
  r.labelled = {Summarise(baselines[kLabelItem]), Summarise(held_out[kLabelItem])};
  r.oracle = {ItemSummary{}, Summarise(held_out[kOracleItem])};
  r.oracle_mask = OracleOf(sequence, root);
  if (r.label && r.oracle_mask) r.oracle_agreement = FrameAgreement(ParseMaskLine(r.label->mask), *r.oracle_mask);
  const nlohmann::json config_json = nlohmann::json::parse(sequence.config_json);
  FarmConfig config = FarmConfig::FromJson(config_json, "database");
  // Made before the key: every backend's σ_a was the config's.
  if (!config_json.contains("noise")) config.noise = "fixed";
  r.total_known = !r.candidates.empty();
  // The refinement's budget is what it may use at most, so the total is an upper bound until the
  // sequence is labelled (then it is what was done).
  r.runs_total = static_cast<long>(config.runs) *
                     (config.samples + 3 + static_cast<long>(r.candidates.size())) +
                 (config.method == "refined" ? static_cast<long>(config.RefineBudget()) : 0L) +
                 static_cast<long>(config.EvalRuns()) * (r.oracle_mask ? 4 : 3);
  r.runs_total = std::max(r.runs_total, r.runs_done);
  const MeasuredNoise measured = MeasureNoise(runs, config.runs);
  r.noise = config.Noise();
  const NoiseModel decisions = SequenceNoise(config, measured);
  r.sigma_a = decisions.sigma_a;
  r.sigma_r = decisions.sigma_r;
  r.run_spread = measured.run_spread;
  return r;
}

std::vector<SequenceStatus> LoadStatus(const Database& db, int jobs) {
  std::vector<SequenceStatus> out;
  for (const SequenceRecord& s : db.Sequences()) {
    const SequenceResults r = LoadResults(db, s);
    const bool labelled = s.stage == SequenceStage::kLabelled;
    SequenceStatus status;
    status.sequence = s.name;
    status.stage = s.stage;
    status.failure = s.failure;
    status.runs_done = r.runs_done;
    status.runs_total = labelled ? r.runs_done : r.runs_total;
    status.runs_total_final = r.total_known || labelled;
    status.failures = r.failures;
    const double per_run = r.runs_done ? r.run_seconds / r.runs_done : 0.0;
    const long remaining = labelled ? 0 : std::max(0L, r.runs_total - r.runs_done);
    status.eta_seconds = remaining * per_run / std::max(1, jobs);
    out.push_back(status);
  }
  return out;
}

}  // namespace maskfarm
