#pragma once
// Reading an annotation back from the database: what `status`, `export` and `report` show.

#include "core/temporal_mask.h"
#include "db/database.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

// Medians over an item's runs, and the spread of its USM over them.
struct ItemSummary {
  int runs = 0;
  int failures = 0;  // crashed, timed out or failed runs
  std::optional<double> usm, ate_rmse, tracking_rate;
  std::optional<double> usm_min, usm_max;
};

// One mask's figures: on the seeds that chose the label (in-sample) and on held-out seeds.
struct MaskSummaries {
  ItemSummary in_sample, held_out;
};

struct SequenceResults {
  SequenceRecord sequence;
  std::string root;                 // the sequence's folder, absolute (resolved from the record)
  std::vector<std::string> images;  // its frame images, absolute
  std::optional<LabelRecord> label;
  MaskSummaries no_mask, full_mask, labelled, oracle;  // oracle: held-out only, where there is one
  std::optional<TemporalMask> oracle_mask;
  std::optional<double> oracle_agreement;  // of the label's frame x class decisions
  std::map<std::string, long> stage_runs;  // SLAM runs spent per stage
  std::vector<RColumnRecord> r;
  std::vector<CandidateRecord> candidates;
  long runs_done = 0, runs_total = 0, failures = 0;  // total: known once candidates exist
  bool total_known = false;
  double run_seconds = 0.0;  // summed over done runs
  // The noise model the decisions used: "fixed" or "runs" (annotator/sequence_noise.h), the σ_a
  // it came to, the config's σ_r, and the spread of the sample runs σ_a was measured from.
  std::string noise;
  double sigma_a = 0.0, sigma_r = 0.0, run_spread = 0.0;
};

// `dataset_root` re-points the records' relative paths (default: the dataset folder annotate found
// the sequence in).
SequenceResults LoadResults(const Database& db, const SequenceRecord& sequence,
                            const std::string& dataset_root = "");

// The fraction of frame x class decisions two masks share (0 when their shapes differ).
double FrameAgreement(const TemporalMask& a, const TemporalMask& b);

// Where a sequence stands, for `maskfarm status`.
struct SequenceStatus {
  std::string sequence;
  SequenceStage stage = SequenceStage::kSampling;
  std::string failure;  // non-empty: the sequence stopped in `stage`, and why
  long runs_done = 0;
  long runs_total = 0;
  bool runs_total_final = false;  // false while the candidate count is unknown
  long failures = 0;
  double eta_seconds = 0.0;  // from the mean run time so far, on `jobs` workers
};

std::vector<SequenceStatus> LoadStatus(const Database& db, int jobs);

}  // namespace maskfarm
