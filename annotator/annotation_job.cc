#include "annotator/annotation_job.h"

#include "dataset/sequence_reader.h"
#include "db/database.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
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
                             " (its images, masks, ground truth, stamps or calibration) changed since it was annotated" + hint);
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

// One line: the end of a failed run's stderr, newlines folded.
std::string OneLine(const std::string& tail) {
  std::string line;
  for (char c : tail.size() > 300 ? tail.substr(tail.size() - 300) : tail) {
    line += c == '\n' || c == '\r' ? ' ' : c;
  }
  const size_t first = line.find_first_not_of(' ');
  return first == std::string::npos ? std::string("(no output)") : line.substr(first);
}

// Why a stage's recorded runs do not let the sequence go on, or nothing.
std::optional<std::string> StageFailure(const Stage& stage, const std::vector<PlannedRun>& planned,
                                        const SequenceState& state, double max_failure_rate) {
  std::map<Database::RunKey, const RunRecord*> recorded;
  for (const RunRecord& r : state.runs) recorded[{r.kind, r.item, r.repetition}] = &r;
  long errors = 0, not_ok = 0;
  const RunRecord* example = nullptr;
  std::map<std::string, std::pair<int, int>> baselines;  // item -> (runs, runs not ok)
  for (const PlannedRun& run : planned) {
    const RunRecord* r = recorded.at(run.Key());
    const bool ok = r->status == RunStatus::kOk;
    errors += r->status == RunStatus::kError;
    not_ok += !ok;
    if (!ok && (!example || r->status == RunStatus::kError)) example = r;
    if (run.kind == RunKind::kBaseline) {
      baselines[run.item].first += 1;
      baselines[run.item].second += !ok;
    }
  }
  std::string reason;
  const std::string counts = std::to_string(planned.size()) + " runs of stage " + stage.name;
  if (errors > 0) {
    reason = std::to_string(errors) + " of " + counts + " could not be done";
  } else if (not_ok > max_failure_rate * static_cast<double>(planned.size())) {
    reason = std::to_string(not_ok) + " of " + counts + " did not end ok (max_failure_rate " +
             std::to_string(max_failure_rate).substr(0, 4) + ")";
  } else {
    for (const auto& [item, count] : baselines) {
      if (count.first > 0 && count.second == count.first) reason = "the baseline " + item + " never ran ok";
    }
  }
  if (reason.empty()) return std::nullopt;
  return reason + "; e.g. " + RunKindName(example->kind) + " " + example->item + " " +
         RunStatusName(example->status) + " (exit " + std::to_string(example->exit_code) +
         "): " + OneLine(example->stderr_tail);
}

void ReportLabelled(const SequenceState& state) {
  const auto scores = state.ItemScores();
  std::cerr << "annotate: " << state.sequence->name << " labelled; held-out median USM: never mask "
            << scores.at({RunKind::kHeldOut, kNoMaskItem}) << ", always mask "
            << scores.at({RunKind::kHeldOut, kFullMaskItem}) << ", label "
            << scores.at({RunKind::kHeldOut, kLabelItem});
  const auto oracle = scores.find({RunKind::kHeldOut, kOracleItem});
  if (oracle != scores.end()) std::cerr << ", oracle " << oracle->second;
  std::cerr << "\n";
}

// Does the stage's planned runs that are not recorded. A stage may plan in rounds (what it needs
// next depends on what its runs so far gave), so it plans again until nothing planned is missing,
// or until a round has runs that could not be done. Returns the last plan, all of it recorded;
// `state` is left as recorded.
std::vector<PlannedRun> DoPlannedRuns(Database& db, const StageContext& context, const Stage& stage,
                                      const ExecuteRuns& execute, SequenceState& state) {
  const RecordRun record = [&](const RunRecord& run) { db.PutRun(run); };
  std::vector<PlannedRun> planned = stage.plan(context, state);
  std::vector<PlannedRun> missing = NotRecorded(planned, state);
  while (!missing.empty()) {
    execute(missing, stage.name + " " + context.Name(), record);
    state = LoadState(db, context.Name());
    bool errors = false;
    for (const PlannedRun& run : missing) {
      const RunRecord* recorded = state.FindRun(run.Key());
      if (!recorded) {
        throw std::runtime_error(db.Path() + ": " + context.Name() + ": runs of stage " +
                                 stage.name + " were not recorded");
      }
      errors |= !IsFinal(recorded->status);
    }
    if (errors) break;  // the stage's failure check stops the sequence
    planned = stage.plan(context, state);
    missing = NotRecorded(planned, state);
  }
  return planned;
}

}  // namespace

std::optional<std::string> AdvanceSequence(Database& db, const StageContext& context,
                                           const StageList& stages, const ExecuteRuns& execute) {
  for (const auto& stage : stages) {
    SequenceState state = LoadState(db, context.Name());
    if (!stage.IsDue(state)) continue;
    if (state.sequence && !state.sequence->failure.empty()) {
      db.SetFailure(context.Name(), "");  // try it again
    }
    const std::vector<PlannedRun> planned = DoPlannedRuns(db, context, stage, execute, state);
    if (auto failure = StageFailure(stage, planned, state, context.config.max_failure_rate)) {
      db.SetFailure(context.Name(), *failure);
      return failure;
    }
    RecordDerived(db, context.Name(), stage.derive(context, state), stage.moves_to);
  }
  return std::nullopt;
}

void Annotate(const AnnotateOptions& options) {
  options.config.Check();
  // Everything that can fail on the input fails here, before the database is opened for writing.
  std::vector<PreparedSequence> prepared;
  for (Sequence& s : ChosenSequences(options)) {
    if (options.redo.count(s.name)) RemoveDerivedFiles(options.database, s.name);
    prepared.push_back(Prepare(std::move(s), options.config, options.database, options.progress));
  }
  if (std::filesystem::exists(options.database)) {
    const Database existing(options.database, Database::Mode::kReadOnly);
    for (const auto& p : prepared) CheckRecorded(existing, p, options);
  }
  Database db(options.database);
  const StageList stages = AnnotationStages(options.config);
  std::vector<std::string> failed;
  for (const auto& p : prepared) {
    if (options.redo.count(p.sequence.name) && db.FindSequence(p.sequence.name)) {
      db.DeleteSequence(p.sequence.name);
    }
    const StageContext context{p, options.config};
    WorkerRunExecutor workers(p, options.config, options.database, options.jobs, options.progress);
    const auto failure = AdvanceSequence(
        db, context, stages,
        [&](const std::vector<PlannedRun>& runs, const std::string& what,
            const RecordRun& record) { workers(runs, what, record); });
    if (failure) {
      failed.push_back(p.sequence.name + " failed: " + *failure);
      std::cerr << "annotate: " << failed.back() << "\n";
    } else if (options.progress) {
      ReportLabelled(LoadState(db, p.sequence.name));
    }
  }
  if (!failed.empty()) {
    throw std::runtime_error(db.Path() + ": " + std::to_string(failed.size()) + " of " +
                             std::to_string(prepared.size()) + " sequence(s) failed (maskfarm status " +
                             "says why; fix the cause and run again, or --redo): " + failed.front());
  }
}

}  // namespace maskfarm
