#pragma once
// `maskfarm slurm`: an annotation as a chain of Slurm jobs (docs/cluster.md). A cycle is one job
// array whose tasks each do a shard of the pending runs (annotate --shard) on node-local scratch,
// then one step, after the whole array (afterany), that merges the shards into the main database,
// advances the stages (annotate --no-runs) and starts the next cycle with this same command,
// until every sequence is labelled. Failed or preempted array tasks cost nothing but time: their
// runs are still pending at the step, and the next cycle plans them again.

#include <string>
#include <vector>

namespace maskfarm {

struct SlurmOptions {
  std::string dataset;   // absolute paths: the scripts run in other working directories
  std::string database;  // the main database
  std::string config;    // farm config file; empty: the defaults
  std::string maskfarm;  // the binary the scripts call
  int tasks = 4;          // array tasks (shards) per cycle
  int cpus_per_task = 1;  // each task runs this many SLAM workers
  std::string partition;  // empty: the cluster's default
  std::string time;       // per task, sbatch --time; empty: the partition's default
  std::vector<std::string> sbatch_args;  // more sbatch options, each one word (e.g. --account=x)
  // Shell words evaluated on the node: where shards and the step's copy of the database live.
  std::string scratch = "${SLURM_TMPDIR:-${TMPDIR:-/tmp}}";
  // What a cycle of shards costs beyond its runs (queueing, start-up, the step): a round of runs
  // that the step can do in this many seconds on its own CPUs, it does itself (annotate
  // --step-seconds). 0: every round goes to shards.
  double cycle_seconds = 60;
  int cycle = 0;          // the cycle this call starts
  int max_cycles = 1000;  // refuse to start a cycle beyond this
  int max_stalls = 3;     // stop after this many cycles in a row that recorded nothing new
  bool submit = false;    // without it, the scripts are only written
  // The sequences the scripts annotate (--sequences); RunSlurmCycle sets them to those maskfarm
  // check finds usable, so that one bad sequence does not stop every step.
  std::vector<std::string> sequences;

  void Check() const;  // throws std::invalid_argument
};

// The folder of the scripts, logs and shards: beside the main database.
std::string SlurmDir(const std::string& database);

// Writes shard.sh and step.sh into SlurmDir(database); returns their paths.
std::vector<std::string> WriteSlurmScripts(const SlurmOptions& options);

// What `maskfarm slurm` does: writes the scripts and, with `submit`, submits the next cycle (the
// step alone when the main database does not exist yet; nothing once every sequence is labelled).
// Prints what it did on stdout. Throws std::runtime_error when a sequence failed (in a chain under
// way; a new chain tries it again), when the cycles stall or run out, or when sbatch refuses.
void RunSlurmCycle(const SlurmOptions& options);

}  // namespace maskfarm
