#include "results/results.h"

#include "annotator/farm_config.h"
#include "annotator/planned_run.h"
#include "core/statistics.h"
#include "core/temporal_mask.h"

#include <algorithm>
#include <map>

namespace maskfarm {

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
  }
  if (!ate.empty()) s.ate_rmse = Median(ate);
  return s;
}

}  // namespace

SequenceResults LoadResults(const Database& db, const SequenceRecord& sequence) {
  SequenceResults r;
  r.sequence = sequence;
  r.label = db.FindLabel(sequence.name);
  r.r = db.RColumns(sequence.name);
  r.candidates = db.Candidates(sequence.name);
  const auto runs = db.Runs(sequence.name);
  std::map<std::string, std::vector<const RunRecord*>> baselines;
  for (const RunRecord& run : runs) {
    ++r.runs_done;
    r.run_seconds += run.seconds;
    if (run.status != RunStatus::kOk) ++r.failures;
    if (run.kind == RunKind::kBaseline) baselines[run.item].push_back(&run);
  }
  r.no_mask = Summarise(baselines[kNoMaskItem]);
  r.full_mask = Summarise(baselines[kFullMaskItem]);
  r.labelled = Summarise(baselines[kLabelItem]);
  const FarmConfig config = FarmConfig::FromJson(nlohmann::json::parse(sequence.config_json), "database");
  r.total_known = !r.candidates.empty();
  r.runs_total = static_cast<long>(config.runs) *
                 (config.samples + 3 + static_cast<long>(r.candidates.size()));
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
