#pragma once
// What every kind of annotate job (whole, shard, stages only) checks and picks before it runs
// anything: the chosen sequences, that the database records them with this config and data, and
// which planned runs are still to do.

#include "annotator/farm_config.h"
#include "annotator/planned_run.h"
#include "annotator/prepared_sequence.h"
#include "annotator/sequence_state.h"
#include "dataset/sequence_check.h"

#include <set>
#include <string>
#include <vector>

namespace maskfarm {

class Database;

// The sequences of `dataset` (or only those named) that maskfarm check finds usable, and the
// verdicts on those it does not. A name in `names` or `redo` the dataset does not hold throws
// UsageError.
struct ChosenSequences {
  std::vector<Sequence> usable;
  std::vector<SequenceCheck> refused;
};
ChosenSequences ChooseSequences(const std::string& dataset, const std::vector<std::string>& names,
                                const std::set<std::string>& redo, const CheckOptions& options);

// The dataset folder as the records' paths start from: absolute; a single sequence given as the
// dataset is its own root.
std::string DatasetRoot(const std::string& dataset);

// Throws when `db` records the sequence with another config or other data (unless it is to be
// redone), with a message naming the difference and the way out.
void CheckRecorded(const Database& db, const PreparedSequence& p, const FarmConfig& config,
                   const std::set<std::string>& redo);

// The planned runs that `state` does not record for good.
std::vector<PlannedRun> NotRecorded(std::vector<PlannedRun> planned, const SequenceState& state);

}  // namespace maskfarm
