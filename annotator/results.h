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

// The label as frames x classes 0/1.
std::vector<std::vector<int>> LabelMatrix(const LabelRecord& label, int frames, int classes);

}  // namespace maskfarm
