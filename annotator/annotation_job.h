#pragma once
// `maskfarm annotate`: the self-supervised annotation of a dataset (paper, Sec. 3.2), as a
// resumable batch job whose every finished run is committed to SQLite.

#include "annotator/farm_config.h"
#include "annotator/run_executor.h"
#include "annotator/stage.h"
#include "dataset/sequence_check.h"

#include <functional>
#include <set>
#include <string>
#include <vector>

namespace maskfarm {

class Database;

struct AnnotateOptions {
  std::string dataset;
  std::string database;
  FarmConfig config;
  bool config_given = false;           // from --config (a shard without it takes the main database's)
  int jobs = 0;                        // worker processes; 0 = UsableCpus()
  std::vector<std::string> sequences;  // only these (all when empty)
  std::set<std::string> redo;          // start these again even when recorded with another config
  CheckOptions check;                  // what makes a sequence usable (maskfarm check)
  bool progress = true;                // on stderr
  // Feature caches (content-keyed, written whole): empty = DefaultCacheDir(database). Shards on
  // many nodes share one on the cluster's file system, so it is built once.
  std::string cache_dir;
  // Advance the stages as far as the recorded runs allow and do no SLAM run (the step between
  // rounds of shards; docs/cluster.md).
  bool no_runs = false;
  // With no_runs: still do, here, a round of missing runs that takes at most this many seconds
  // (its runs x the median recorded run duration / jobs). On a cluster such a round costs less
  // in the step than a cycle of shards does in queueing and start-up. 0: none.
  double step_seconds = 0;
};

// Every chosen sequence is checked first (maskfarm check, then what the config needs): the
// unusable ones are skipped, reported and recorded as such (status shows why), the others
// annotated. Throws std::runtime_error at the end when a sequence was skipped or failed, naming
// them; std::runtime_error / std::invalid_argument with a one-line message naming the file and the
// problem when the job cannot start. Nothing of a sequence is written before it passed its checks.
void Annotate(const AnnotateOptions& options);

// The job loop for one sequence: for each stage that is due, do its planned runs that are not
// recorded (each committed as it finishes), then record what it derives in one transaction.
// Without `execute`, no run is done: the loop stops at the first stage with runs to do; so it does
// at the first round of missing runs that `takes_round` (when given) declines.
// A stage whose runs could not all be done, or failed beyond `max_failure_rate`, or whose
// baselines never ran, stops the sequence: its failure is recorded and returned (one line). Returns
// nothing once the last stage is done; throws when the job itself breaks (what is committed
// stays: calling it again resumes, and tries a failed sequence again).
using TakesRound = std::function<bool(const std::vector<PlannedRun>& missing, const SequenceState& state)>;
std::optional<std::string> AdvanceSequence(Database& db, const StageContext& context,
                                           const StageList& stages, const ExecuteRuns& execute,
                                           const TakesRound& takes_round = nullptr);

}  // namespace maskfarm
