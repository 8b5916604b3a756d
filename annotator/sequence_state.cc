#include "annotator/sequence_state.h"

#include "core/statistics.h"

#include <stdexcept>

namespace maskfarm {

std::set<Database::RunKey> SequenceState::RunKeys() const {
  std::set<Database::RunKey> keys;
  for (const RunRecord& r : runs) {
    if (IsFinal(r.status)) keys.insert({r.kind, r.item, r.repetition});
  }
  return keys;
}

std::map<std::pair<RunKind, std::string>, double> SequenceState::ItemScores() const {
  std::map<std::pair<RunKind, std::string>, std::vector<double>> scores;
  for (const RunRecord& r : runs) scores[{r.kind, r.item}].push_back(r.score);
  std::map<std::pair<RunKind, std::string>, double> medians;
  for (auto& [key, values] : scores) medians[key] = Median(values);
  return medians;
}

std::vector<double> SequenceState::MedianScores(RunKind kind,
                                                const std::vector<std::string>& items) const {
  const auto scores = ItemScores();
  std::vector<double> values;
  for (const std::string& item : items) values.push_back(scores.at({kind, item}));
  return values;
}

const RunRecord* SequenceState::FindRun(const Database::RunKey& key) const {
  for (const RunRecord& r : runs) {
    if (Database::RunKey{r.kind, r.item, r.repetition} == key) return &r;
  }
  return nullptr;
}

SequenceState LoadState(const Database& db, const std::string& sequence) {
  SequenceState state;
  state.sequence = db.FindSequence(sequence);
  if (!state.sequence) return state;
  state.samples = db.Samples(sequence);
  state.runs = db.Runs(sequence);
  state.r_columns = db.RColumns(sequence);
  state.candidates = db.Candidates(sequence);
  state.label = db.FindLabel(sequence);
  return state;
}

void RecordDerived(Database& db, const std::string& sequence, const DerivedRecords& derived,
                   std::optional<SequenceStage> from, SequenceStage next) {
  db.Transaction([&] {
    const std::optional<SequenceRecord> now = db.FindSequence(sequence);
    const std::optional<SequenceStage> stage = now ? std::optional<SequenceStage>(now->stage) : std::nullopt;
    if (stage != from) {
      throw std::runtime_error(db.Path() + ": " + sequence + " is at stage " +
                               (stage ? SequenceStageName(*stage) : std::string("(none)")) + ", not " +
                               (from ? SequenceStageName(*from) : std::string("(none)")) +
                               ": another job changed it meanwhile; nothing of this stage was recorded");
    }
    if (derived.sequence) {
      SequenceRecord record = *derived.sequence;
      record.stage = next;
      db.PutSequence(record);
    }
    for (const SampleRecord& s : derived.samples) db.PutSample(s);
    for (const RColumnRecord& r : derived.r_columns) db.PutRColumn(r);
    for (const CandidateRecord& c : derived.candidates) db.PutCandidate(c);
    if (derived.label) db.PutLabel(*derived.label);
    db.SetStage(sequence, next);
  });
}

}  // namespace maskfarm
