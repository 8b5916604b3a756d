#include "annotator/shard_job.h"

#include "annotator/interrupt_notice.h"
#include "annotator/job_input.h"
#include "db/database.h"
#include "db/job_lock.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>

namespace maskfarm {

namespace {

// A snapshot (no locks, no -shm: what a shared file system needs) is right only while nothing
// writes the main database; a WAL with content says someone does or did without closing (a
// snapshot would not see it), so then the main database is read with locks.
Database::Mode MainMode(const std::string& main) {
  std::error_code error;
  const auto wal = std::filesystem::file_size(main + "-wal", error);
  return !error && wal > 0 ? Database::Mode::kReadOnly : Database::Mode::kSnapshot;
}

// The runs of a sequence's due stage that `main` does not hold yet, in plan order.
std::vector<PlannedRun> PendingRuns(const StageContext& context, const StageList& stages,
                                    const SequenceState& state) {
  if (!state.sequence || !state.sequence->failure.empty()) return {};
  for (const Stage& stage : stages) {
    if (stage.IsDue(state)) return NotRecorded(stage.plan(context, state), state);
  }
  return {};
}

// The shard database's record of the sequence: the main one's, the first time.
void RecordSequence(Database& shard, const SequenceRecord& main_record) {
  const auto held = shard.FindSequence(main_record.name);
  if (!held) {
    shard.PutSequence(main_record);
  } else if (held->config_hash != main_record.config_hash || held->data_hash != main_record.data_hash) {
    throw std::runtime_error(shard.Path() + ": holds sequence " + main_record.name +
                             " of another config or data than the main database; remove it");
  }
}

// The outcome columns two runs of the same key must agree on (a re-run shard takes other seconds
// and may need other attempts, but draws the same).
bool SameOutcome(const RunRecord& a, const RunRecord& b) {
  return a.seed == b.seed && a.status == b.status && a.exit_code == b.exit_code &&
         a.frames == b.frames && a.tracked == b.tracked && a.tracking_rate == b.tracking_rate &&
         a.ate_rmse == b.ate_rmse && a.usm == b.usm && a.score == b.score;
}

void CheckSameSequence(const std::string& shard_path, const SequenceRecord& shard,
                       const std::optional<SequenceRecord>& main, const std::string& main_path) {
  const std::string what = shard_path + ": sequence " + shard.name;
  if (!main) throw std::runtime_error(what + " is not in " + main_path);
  if (main->config_hash != shard.config_hash) {
    throw std::runtime_error(what + " was annotated with another config than in " + main_path);
  }
  if (main->data_hash != shard.data_hash) {
    throw std::runtime_error(what + " was annotated from other data than in " + main_path);
  }
}

std::string RunName(const RunRecord& r) {
  return RunKindName(r.kind) + " " + r.item + " repetition " + std::to_string(r.repetition);
}

// Merges one shard's runs of one sequence into `main` (inside the caller's transaction).
void MergeSequence(Database& main, const Database& shard, const SequenceRecord& sequence,
                   MergeSummary& summary) {
  std::map<Database::RunKey, RunRecord> held;
  for (RunRecord& r : main.Runs(sequence.name)) held[{r.kind, r.item, r.repetition}] = std::move(r);
  for (const RunRecord& r : shard.Runs(sequence.name)) {
    const auto it = held.find({r.kind, r.item, r.repetition});
    if (it != held.end() && IsFinal(it->second.status)) {
      if (!IsFinal(r.status) || SameOutcome(it->second, r)) {
        ++summary.identical;
        continue;
      }
      throw std::runtime_error(shard.Path() + ": " + sequence.name + " " + RunName(r) +
                               " differs from the run in " + main.Path() + " (score " +
                               std::to_string(r.score) + " against " +
                               std::to_string(it->second.score) + ")");
    }
    // New, or a run that could not be done before (an error run is to be done again).
    main.PutRun(r);
    held[{r.kind, r.item, r.repetition}] = r;
    ++summary.added;
  }
}

}  // namespace

ShardSpec ShardSpec::Parse(const std::string& text) {
  ShardSpec spec;
  char slash = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &spec.index, &slash, &spec.count, &rest) != 3 ||
      slash != '/' || spec.count < 1 || spec.index < 0 || spec.index >= spec.count) {
    throw std::invalid_argument("--shard '" + text + "': expected I/N with 0 <= I < N");
  }
  return spec;
}

namespace {

// The config a shard runs with: --config's, or else the one the main database recorded (a shard
// does what the main job planned; CheckRecorded still checks every sequence against it).
FarmConfig ShardConfig(const Database& main, const AnnotateOptions& a) {
  if (a.config_given) return a.config;
  const std::vector<SequenceRecord> recorded = main.Sequences();
  if (recorded.empty()) return a.config;
  return FarmConfig::FromJson(nlohmann::json::parse(recorded.front().config_json), main.Path());
}

}  // namespace

long AnnotateShard(const ShardOptions& options) {
  const JobLock lock(options.annotate.database, "annotate --shard");
  const InterruptNotice notice("annotate --shard", "the runs it did stay in " + options.annotate.database +
                                                       ": run the same command again to resume");
  const Database main(options.main, MainMode(options.main));
  AnnotateOptions a = options.annotate;
  a.config = ShardConfig(main, options.annotate);
  a.config.Check();
  const std::string cache_dir = a.cache_dir.empty() ? DefaultCacheDir(options.main) : a.cache_dir;
  std::vector<PreparedSequence> prepared;
  // The main job recorded only the sequences that passed the checks; the others are not planned.
  for (Sequence& s : ChooseSequences(a.dataset, a.sequences, {}, a.check).usable) {
    if (!main.FindSequence(s.name)) continue;
    prepared.push_back(Prepare(std::move(s), a.config, cache_dir, a.progress));
    prepared.back().dataset_root = DatasetRoot(a.dataset);
    CheckRecorded(main, prepared.back(), a.config, {});
  }
  // Round-robin over every sequence's pending runs: a long sequence and many short ones both
  // spread over all shards.
  const StageList stages = AnnotationStages(a.config);
  std::vector<std::vector<PlannedRun>> mine(prepared.size());
  long position = 0, held = 0;
  for (size_t i = 0; i < prepared.size(); ++i) {
    const StageContext context{prepared[i], a.config};
    for (PlannedRun& run : PendingRuns(context, stages, LoadState(main, context.Name()))) {
      if (position++ % options.shard.count == options.shard.index) mine[i].push_back(std::move(run));
    }
  }
  Database shard(a.database);
  for (size_t i = 0; i < prepared.size(); ++i) {
    if (mine[i].empty()) continue;
    const StageContext context{prepared[i], a.config};
    RecordSequence(shard, *main.FindSequence(context.Name()));
    held += static_cast<long>(mine[i].size());
    const std::vector<PlannedRun> missing = NotRecorded(mine[i], LoadState(shard, context.Name()));
    if (missing.empty()) continue;
    WorkerRunExecutor workers(prepared[i], a.config, a.database, a.jobs, a.progress);
    workers(missing, "shard " + std::to_string(options.shard.index) + "/" +
                         std::to_string(options.shard.count) + " " + context.Name(),
            [&](const RunRecord& run) { shard.PutRun(run); });
  }
  return held;
}

MergeSummary MergeShards(const std::string& main_path, const std::vector<std::string>& shard_paths) {
  // A merge adds to an annotation: it never starts one (a missing MAIN is a wrong path).
  if (Database::IsNew(main_path)) {
    throw std::runtime_error(main_path + ": no such database (or an empty file): merge adds shards to a main database "
                             "that annotate made");
  }
  const JobLock lock(main_path, "merge");
  std::vector<std::unique_ptr<Database>> shards;
  for (const std::string& path : shard_paths) {
    shards.push_back(std::make_unique<Database>(path, Database::Mode::kReadOnly));
  }
  Database main(main_path);
  MergeSummary summary;
  main.Transaction([&] {
    for (const auto& shard : shards) {
      for (const SequenceRecord& sequence : shard->Sequences()) {
        CheckSameSequence(shard->Path(), sequence, main.FindSequence(sequence.name), main.Path());
        MergeSequence(main, *shard, sequence, summary);
      }
    }
  });
  return summary;
}

}  // namespace maskfarm
