#include "annotator/results.h"

#include "annotator/annotation_job.h"
#include "annotator/farm_config.h"
#include "sampler/temporal_mask.h"

#include <map>

namespace maskfarm {

namespace {

ItemSummary Summarise(const std::vector<const RunRecord*>& runs) {
  ItemSummary s;
  std::vector<double> usm, ate, tr;
  for (const RunRecord* r : runs) {
    ++s.runs;
    if (r->status != "ok") ++s.failures;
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
    if (run.status != "ok") ++r.failures;
    if (run.kind == RunKind::kBaseline) baselines[run.item].push_back(&run);
  }
  r.no_mask = Summarise(baselines["no_mask"]);
  r.full_mask = Summarise(baselines["full_mask"]);
  r.labelled = Summarise(baselines["label"]);
  const FarmConfig config = FarmConfig::FromJson(nlohmann::json::parse(sequence.config_json), "database");
  r.total_known = !r.candidates.empty();
  r.runs_total = static_cast<long>(config.runs) *
                 (config.samples + 3 + static_cast<long>(r.candidates.size()));
  return r;
}

std::vector<std::vector<int>> LabelMatrix(const LabelRecord& label, int frames, int classes) {
  const TemporalMask mask = ParseMaskLine(label.mask);
  std::vector<std::vector<int>> m(static_cast<size_t>(frames), std::vector<int>(static_cast<size_t>(classes), 0));
  for (int f = 0; f < frames && f < mask.frames; ++f)
    for (int c = 0; c < classes && c < mask.classes; ++c) m[static_cast<size_t>(f)][static_cast<size_t>(c)] = mask.At(f, c);
  return m;
}

}  // namespace maskfarm
