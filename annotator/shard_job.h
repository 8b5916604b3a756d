#pragma once
// One annotation over many machines (docs/cluster.md): the pending runs of each sequence's
// current stage are split into N shards; each shard is done on its own into a shard database,
// the shards are merged into the main one, and the stages advance (Annotate with no_runs). A
// shard is a pure function of (main database, shard index, shard count): every run's mask and
// seed are already decided by the recorded state.

#include "annotator/annotation_job.h"

#include <string>
#include <vector>

namespace maskfarm {

// Shard `index` of `count` ("I/N", 0 <= I < N).
struct ShardSpec {
  int index = 0;
  int count = 1;

  static ShardSpec Parse(const std::string& text);  // throws std::invalid_argument
};

struct ShardOptions {
  AnnotateOptions annotate;  // `database` is the shard's, on local disk
  std::string main;          // the main database the shard reads (never writes)
  ShardSpec shard;
};

// Does the shard's runs that the shard database does not hold yet (a killed shard resumes), and
// nothing else: no stage advances. Runs are taken round-robin over the pending runs of every
// chosen sequence, in plan order. Returns the number of runs the shard holds for this split.
long AnnotateShard(const ShardOptions& options);

struct MergeSummary {
  long added = 0;      // runs new to the main database
  long identical = 0;  // runs it held already, with the same outcome
};

// Merges the runs of `shards` into `main` in one transaction. Refuses (std::runtime_error naming
// the shard file and the reason; `main` unchanged) a shard that is not a database of this schema,
// a sequence that `main` does not record or records with another config or data, and a run whose
// outcome differs from the one `main` holds. Merging a shard again changes nothing.
MergeSummary MergeShards(const std::string& main, const std::vector<std::string>& shards);

}  // namespace maskfarm
