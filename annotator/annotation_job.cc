#include "annotator/annotation_job.h"

#include "annotator/interrupt_notice.h"
#include "annotator/job_input.h"

#include "core/statistics.h"
#include "core/usable_cpus.h"
#include "db/database.h"
#include "db/job_lock.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>

namespace maskfarm {

namespace {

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
// or until a round has runs that could not be done. Returns the last plan, all of it recorded,
// or nothing when runs are missing and there is no `execute`; `state` is left as recorded.
std::optional<std::vector<PlannedRun>> DoPlannedRuns(Database& db, const StageContext& context,
                                                     const Stage& stage, const ExecuteRuns& execute,
                                                     const TakesRound& takes_round, SequenceState& state) {
  const RecordRun record = [&](const RunRecord& run) { db.PutRun(run); };
  std::vector<PlannedRun> planned = stage.plan(context, state);
  std::vector<PlannedRun> missing = NotRecorded(planned, state);
  while (!missing.empty()) {
    if (!execute || (takes_round && !takes_round(missing, state))) return std::nullopt;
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
                                           const StageList& stages, const ExecuteRuns& execute,
                                           const TakesRound& takes_round) {
  for (const auto& stage : stages) {
    SequenceState state = LoadState(db, context.Name());
    if (!stage.IsDue(state)) continue;
    if (state.sequence && !state.sequence->failure.empty()) {
      db.SetFailure(context.Name(), "");  // try it again
    }
    const auto planned = DoPlannedRuns(db, context, stage, execute, takes_round, state);
    if (!planned) return std::nullopt;  // runs to do, and none to be done here
    if (auto failure = StageFailure(stage, *planned, state, context.config.max_failure_rate)) {
      db.SetFailure(context.Name(), *failure);
      return failure;
    }
    RecordDerived(db, context.Name(), stage.derive(context, state), stage.recorded_as, stage.moves_to);
  }
  return std::nullopt;
}

// The step's rule (AnnotateOptions::step_seconds): rounds short enough to do here. Without a
// recorded run to time, none is.
TakesRound ShortRounds(double step_seconds, int jobs) {
  return [=](const std::vector<PlannedRun>& missing, const SequenceState& state) {
    std::vector<double> seconds;
    for (const RunRecord& r : state.runs) {
      if (r.status == RunStatus::kOk) seconds.push_back(r.seconds);
    }
    if (seconds.empty()) return false;
    return static_cast<double>(missing.size()) * Median(seconds) / jobs <= step_seconds;
  };
}

void Annotate(const AnnotateOptions& options) {
  options.config.Check();
  const JobLock lock(options.database, "annotate");
  const InterruptNotice notice("annotate", "every run recorded so far stays in " + options.database +
                                               ": run the same command again to resume");
  const std::string cache_dir =
      options.cache_dir.empty() ? DefaultCacheDir(options.database) : options.cache_dir;
  // Everything that can fail on the input fails here, before the database is opened for writing.
  std::vector<PreparedSequence> prepared;
  for (Sequence& s : ChosenSequences(options.dataset, options.sequences)) {
    if (options.redo.count(s.name)) RemoveDerivedFiles(options.database, s.name);
    prepared.push_back(Prepare(std::move(s), options.config, cache_dir, options.progress));
    prepared.back().dataset_root = DatasetRoot(options.dataset);
  }
  if (!Database::IsNew(options.database)) {
    const Database existing(options.database, Database::Mode::kReadOnly);
    for (const auto& p : prepared) CheckRecorded(existing, p, options.config, options.redo);
  }
  Database db(options.database);
  db.PutMeta("dataset_root", DatasetRoot(options.dataset));  // where the relative paths start, last seen
  const StageList stages = AnnotationStages(options.config);
  std::vector<std::string> failed;
  for (const auto& p : prepared) {
    if (options.redo.count(p.sequence.name) && db.FindSequence(p.sequence.name)) {
      db.DeleteSequence(p.sequence.name);
    }
    const StageContext context{p, options.config};
    WorkerRunExecutor workers(p, options.config, options.database, options.jobs, options.progress);
    ExecuteRuns execute;
    TakesRound takes_round;
    if (!options.no_runs || options.step_seconds > 0) {
      execute = [&](const std::vector<PlannedRun>& runs, const std::string& what,
                    const RecordRun& record) { workers(runs, what, record); };
    }
    if (options.no_runs && options.step_seconds > 0) {
      takes_round = ShortRounds(options.step_seconds, options.jobs > 0 ? options.jobs : UsableCpus());
    }
    const auto failure = AdvanceSequence(db, context, stages, execute, takes_round);
    const SequenceState state = LoadState(db, p.sequence.name);
    if (failure) {
      failed.push_back(p.sequence.name + " failed: " + *failure);
      std::cerr << "annotate: " << failed.back() << "\n";
    } else if (options.progress && state.sequence->stage == SequenceStage::kLabelled) {
      ReportLabelled(state);
    } else if (options.progress) {
      std::cerr << "annotate: " << p.sequence.name << " waits for the runs of stage "
                << SequenceStageName(state.sequence->stage) << "\n";
    }
  }
  if (!failed.empty()) {
    throw std::runtime_error(db.Path() + ": " + std::to_string(failed.size()) + " of " +
                             std::to_string(prepared.size()) + " sequence(s) failed (maskfarm status " +
                             "says why; fix the cause and run again, or --redo): " + failed.front());
  }
}

}  // namespace maskfarm
