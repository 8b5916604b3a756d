#pragma once
// Reading an annotation back from the database: what `status`, `export` and `report` show.

#include "db/database.h"

#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

// Medians over an item's runs.
struct ItemSummary {
  int runs = 0;
  int failures = 0;  // crashed, timed out or failed runs
  std::optional<double> usm, ate_rmse, tracking_rate;
};

struct SequenceResults {
  SequenceRecord sequence;
  std::optional<LabelRecord> label;
  ItemSummary no_mask, full_mask, labelled;
  std::vector<RColumnRecord> r;
  std::vector<CandidateRecord> candidates;
  long runs_done = 0, runs_total = 0, failures = 0;  // total: known once candidates exist
  bool total_known = false;
  double run_seconds = 0.0;  // summed over done runs
};

SequenceResults LoadResults(const Database& db, const SequenceRecord& sequence);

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
