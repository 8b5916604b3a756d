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

// Which run a failure message shows: one that could not be done, else one that failed, else a
// lost one.
int Telling(const RunRecord& r) {
  switch (r.status) {
    case RunStatus::kError: return 3;
    case RunStatus::kOk: return 0;
    case RunStatus::kLost: return 1;
    default: return 2;
  }
}

// Why a stage's recorded runs do not let the sequence go on, or nothing.
std::optional<std::string> StageFailure(const Stage& stage, const std::vector<PlannedRun>& planned,
                                        const SequenceState& state, const FarmConfig& config) {
  std::map<Database::RunKey, const RunRecord*> recorded;
  for (const RunRecord& r : state.runs) recorded[{r.kind, r.item, r.repetition}] = &r;
  long errors = 0, not_ok = 0, baseline_runs = 0, baseline_evidence = 0;
  const RunRecord* example = nullptr;
  std::map<std::string, std::pair<int, int>> baselines;  // item -> (runs, runs not ok)
  for (const PlannedRun& run : planned) {
    const RunRecord* r = recorded.at(run.Key());
    // A lost run ended as SLAM runs do (its score is 0): it counts as run, not as evidence.
    const bool ok = r->status == RunStatus::kOk || r->status == RunStatus::kLost;
    errors += r->status == RunStatus::kError;
    not_ok += !ok;
    if (!example || Telling(*r) > Telling(*example)) example = r;
    if (run.kind == RunKind::kBaseline) {
      baselines[run.item].first += 1;
      baselines[run.item].second += !ok;
      // Evidence is what never and always masking say. The label stage runs the label alone:
      // a label that loses the SLAM is a result (a score of 0), not input that says nothing.
      if (run.item == kNoMaskItem || run.item == kFullMaskItem) {
        baseline_runs += 1;
        baseline_evidence += r->status == RunStatus::kOk;
      }
    }
  }
  std::string reason;
  const std::string counts = std::to_string(planned.size()) + " runs of stage " + stage.name;
  if (errors > 0) {
    reason = std::to_string(errors) + " of " + counts + " could not be done";
  } else if (config.TooManyNotOk(static_cast<size_t>(not_ok), planned.size())) {
    reason = std::to_string(not_ok) + " of " + counts + " did not end ok (max_failure_rate " +
             std::to_string(config.max_failure_rate).substr(0, 4) + ")";
  } else {
    for (const auto& [item, count] : baselines) {
      if (count.first > 0 && count.second == count.first) reason = "the baseline " + item + " never ran ok";
    }
    if (reason.empty() && baseline_runs > 0 && baseline_evidence == 0) {
      reason = "no run of the baselines tracked a frame at a ground-truth stamp (all " +
               std::to_string(baseline_runs) + " lost): no evidence to label on";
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
    if (auto failure = StageFailure(stage, *planned, state, context.config)) {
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

namespace {

// The chosen sequences, checked and prepared; a sequence that fails either is refused with its
// verdict, and the others go on.
std::vector<PreparedSequence> PrepareUsable(const AnnotateOptions& options, const std::string& cache_dir,
                                            std::vector<SkippedRecord>& refused) {
  const std::string dataset_root = DatasetRoot(options.dataset);
  ChosenSequences chosen = ChooseSequences(options.dataset, options.sequences, options.redo, options.check);
  for (const SequenceCheck& check : chosen.refused) refused.push_back({check.name, dataset_root, Verdict(check)});
  std::vector<PreparedSequence> prepared;
  for (Sequence& s : chosen.usable) {
    try {
      CheckForConfig(s, options.config);
    } catch (const std::exception& e) {
      refused.push_back({s.name, dataset_root, s.name + ": unusable: " + e.what()});
      continue;
    }
    // What fails from here (a corrupt image, a full disk) stops the job, before the database.
    if (options.redo.count(s.name)) RemoveDerivedFiles(options.database, s.name);
    prepared.push_back(Prepare(std::move(s), options.config, cache_dir, options.progress));
    prepared.back().dataset_root = dataset_root;
  }
  for (const SkippedRecord& r : refused) std::cerr << "annotate: skipped " << r.reason << "\n";
  return prepared;
}

// The job's end: a line per skipped or failed sequence is already out; the exception names them.
void ThrowWhenIncomplete(const std::string& database, size_t sequences, const std::vector<SkippedRecord>& refused,
                         const std::vector<std::string>& failed) {
  if (refused.empty() && failed.empty()) return;
  std::string names;
  for (const SkippedRecord& r : refused) names += (names.empty() ? "" : ", ") + r.name;
  std::string message = database + ": ";
  if (!refused.empty()) {
    message += std::to_string(refused.size()) + " of " + std::to_string(sequences) +
               " sequence(s) skipped as unusable (" + names + "; maskfarm check says why)";
  }
  if (!failed.empty()) {
    message += (refused.empty() ? "" : "; ") + std::to_string(failed.size()) + " of " + std::to_string(sequences) +
               " sequence(s) failed (maskfarm status says why; fix the cause and run again, or --redo): " + failed.front();
  }
  throw std::runtime_error(message);
}

}  // namespace

void Annotate(const AnnotateOptions& options) {
  options.config.Check();
  options.check.Check();
  const JobLock lock(options.database, "annotate");
  const InterruptNotice notice("annotate", "every run recorded so far stays in " + options.database +
                                               ": run the same command again to resume");
  const std::string cache_dir =
      options.cache_dir.empty() ? DefaultCacheDir(options.database) : options.cache_dir;
  // Everything that can fail on the input fails here, before the database is opened for writing.
  std::vector<SkippedRecord> refused;
  const std::vector<PreparedSequence> prepared = PrepareUsable(options, cache_dir, refused);
  if (!Database::IsNew(options.database)) {
    const Database existing(options.database, Database::Mode::kReadOnly);
    for (const auto& p : prepared) CheckRecorded(existing, p, options.config, options.redo);
  }
  Database db(options.database);
  db.Transaction([&] {
    db.PutMeta("dataset_root", DatasetRoot(options.dataset));  // the last seen, for files before version 3
    for (const SkippedRecord& r : refused) db.PutSkipped(r);
    for (const auto& p : prepared) db.DeleteSkipped(p.sequence.name);
  });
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
  ThrowWhenIncomplete(db.Path(), prepared.size() + refused.size(), refused, failed);
}

}  // namespace maskfarm
