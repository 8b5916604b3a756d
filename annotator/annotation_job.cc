#include "annotator/annotation_job.h"

#include "dataset/sequence_reader.h"
#include "db/database.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <stdexcept>

namespace maskfarm {

namespace {

// What differs between two config JSON objects, for a message a person can act on.
std::string ConfigDifference(const std::string& recorded, const std::string& current) {
  const auto a = nlohmann::json::parse(recorded), b = nlohmann::json::parse(current);
  std::string keys;
  for (const auto& [key, value] : b.items()) {
    if (!a.contains(key) || a.at(key) != value) keys += (keys.empty() ? "" : ", ") + key;
  }
  return keys.empty() ? "the config" : keys;
}

void CheckRecorded(const Database& db, const PreparedSequence& p, const AnnotateOptions& options) {
  const auto record = db.FindSequence(p.sequence.name);
  if (!record || options.redo.count(p.sequence.name)) return;
  const std::string hint =
      "; give --redo " + p.sequence.name + " to annotate it again from scratch";
  if (record->config_hash != options.config.Hash()) {
    throw std::runtime_error(
        db.Path() + ": sequence " + p.sequence.name + " was annotated with another " +
        ConfigDifference(record->config_json, options.config.ToJson().dump()) + hint);
  }
  if (record->data_hash != p.data_hash) {
    throw std::runtime_error(db.Path() + ": the data of sequence " + p.sequence.name +
                             " (frames, images or masks) changed since it was annotated" + hint);
  }
}

std::vector<Sequence> ChosenSequences(const AnnotateOptions& options) {
  std::vector<Sequence> found = FindSequences(options.dataset);
  if (options.sequences.empty()) return found;
  std::vector<Sequence> chosen;
  for (const std::string& name : options.sequences) {
    auto it =
        std::find_if(found.begin(), found.end(), [&](const Sequence& s) { return s.name == name; });
    if (it == found.end())
      throw std::runtime_error(options.dataset + ": no sequence named '" + name + "'");
    chosen.push_back(*it);
  }
  return chosen;
}

std::vector<PlannedRun> NotRecorded(std::vector<PlannedRun> planned, const SequenceState& state) {
  const auto done = state.RunKeys();
  planned.erase(std::remove_if(planned.begin(), planned.end(),
                               [&](const PlannedRun& run) { return done.count(run.Key()) > 0; }),
                planned.end());
  return planned;
}

void ReportLabelled(const SequenceState& state) {
  const auto scores = state.ItemScores();
  std::cerr << "annotate: " << state.sequence->name << " labelled; median USM: never mask "
            << scores.at({RunKind::kBaseline, kNoMaskItem}) << ", always mask "
            << scores.at({RunKind::kBaseline, kFullMaskItem}) << ", label "
            << scores.at({RunKind::kBaseline, kLabelItem}) << "\n";
}

}  // namespace

void AdvanceSequence(Database& db, const StageContext& context, const StageList& stages,
                     const ExecuteRuns& execute) {
  const RecordRun record = [&](const RunRecord& run) { db.PutRun(run); };
  for (const auto& stage : stages) {
    SequenceState state = LoadState(db, context.Name());
    if (!stage.IsDue(state)) continue;
    const std::vector<PlannedRun> missing = NotRecorded(stage.plan(context, state), state);
    execute(missing, stage.name + " " + context.Name(), record);
    if (!missing.empty()) state = LoadState(db, context.Name());
    if (!NotRecorded(missing, state).empty()) {
      throw std::runtime_error(db.Path() + ": " + context.Name() + ": runs of stage " +
                               stage.name + " were not recorded");
    }
    RecordDerived(db, context.Name(), stage.derive(context, state), stage.moves_to);
  }
}

void Annotate(const AnnotateOptions& options) {
  options.config.Check();
  // Everything that can fail on the input fails here, before the database is opened for writing.
  std::vector<PreparedSequence> prepared;
  for (Sequence& s : ChosenSequences(options)) {
    prepared.push_back(Prepare(std::move(s), options.config, options.database, options.progress));
  }
  if (std::filesystem::exists(options.database)) {
    const Database existing(options.database, Database::Mode::kReadOnly);
    for (const auto& p : prepared) CheckRecorded(existing, p, options);
  }
  Database db(options.database);
  const StageList stages = PaperStages();
  for (const auto& p : prepared) {
    if (options.redo.count(p.sequence.name) && db.FindSequence(p.sequence.name)) {
      db.DeleteSequence(p.sequence.name);
    }
    const StageContext context{p, options.config};
    WorkerRunExecutor workers(p, options.config, options.database, options.jobs, options.progress);
    AdvanceSequence(db, context, stages,
                    [&](const std::vector<PlannedRun>& runs, const std::string& what,
                        const RecordRun& record) { workers(runs, what, record); });
    if (options.progress) ReportLabelled(LoadState(db, p.sequence.name));
  }
}

}  // namespace maskfarm
