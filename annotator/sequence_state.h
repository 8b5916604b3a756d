#pragma once
// What the database holds for one sequence, read in one go, and what a stage adds to it: the
// input and the output of the stages' pure functions (annotator/stage.h).

#include "db/database.h"

#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace maskfarm {

struct SequenceState {
  std::optional<SequenceRecord> sequence;  // absent: not started
  std::vector<SampleRecord> samples;
  std::vector<RunRecord> runs;
  std::vector<RColumnRecord> r_columns;
  std::vector<CandidateRecord> candidates;
  std::optional<LabelRecord> label;

  // The keys of the runs that are done for good (an error run is to be done again).
  std::set<Database::RunKey> RunKeys() const;
  // The median score of each item over its recorded repetitions.
  std::map<std::pair<RunKind, std::string>, double> ItemScores() const;
  // The same for the given items, in their order; throws when an item has no recorded run.
  std::vector<double> MedianScores(RunKind kind, const std::vector<std::string>& items) const;
  const RunRecord* FindRun(const Database::RunKey& key) const;
};

SequenceState LoadState(const Database& db, const std::string& sequence);

// What a stage records once its runs are done, all in one transaction.
struct DerivedRecords {
  std::optional<SequenceRecord> sequence;  // a new sequence
  std::vector<SampleRecord> samples;
  std::vector<RColumnRecord> r_columns;
  std::vector<CandidateRecord> candidates;
  std::optional<LabelRecord> label;
};

// Writes `derived` for `sequence` and moves the sequence from stage `from` (none: not recorded yet)
// to `next`, in one transaction. Throws, writing nothing, when the sequence is no longer at
// `from`: what was derived came from a state another writer has changed since (the job lock
// keeps a second job out; this is the second line of defence).
void RecordDerived(Database& db, const std::string& sequence, const DerivedRecords& derived,
                   std::optional<SequenceStage> from, SequenceStage next);

}  // namespace maskfarm
