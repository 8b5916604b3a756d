// What sharding costs: one sequence at the demo's size (300 frames at 640x480, 60 samples x 3
// runs, k0 = k1 = 25) annotated plainly, then split into 1, 2 and 4 shards run one after another
// on this machine (each shard with every core), cycle by cycle as `maskfarm slurm` runs them:
// shards, merge, advance. Printed, as shares of the plain job's SLAM time (the sum of its runs'
// durations / jobs):
//   - SLAM time: the sharded runs' durations against the plain ones' (does sharding make runs
//     dearer?);
//   - merge and advance: the wall time of every step between cycles (one process, as on Slurm);
//   - shard start-up and tail: each shard's wall time minus its runs' durations / jobs (process
//     and worker start-up, hashing the data, planning, and the tail of its runs);
//   - end to end: the sequential wall time against the plain job's.
// Target: sharding and merging (the first two) < 3 %. The sharded databases must equal the plain
// one run for run.
#include "db/database.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Bench {
  std::string maskfarm;
  fs::path dir;

  std::string Dataset() const { return (dir / "dataset").string(); }
  std::string Config() const { return (dir / "farm.json").string(); }

  void Run(const std::string& arguments) const {
    const std::string command = maskfarm + " " + arguments + " --quiet";
    if (std::system(command.c_str()) != 0) {
      std::fprintf(stderr, "shard_bench: failed: %s\n", command.c_str());
      std::exit(1);
    }
  }
  void Fresh(const std::string& db) const {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(dir / (db + suffix));
  }
  std::string Annotate(const std::string& db, const std::string& extra = "") const {
    return "annotate " + Dataset() + " --db " + (dir / db).string() + " --config " + Config() +
           " --cache " + (dir / "cache").string() + " " + extra;
  }
};

double Seconds(const std::chrono::steady_clock::time_point& start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool Labelled(const fs::path& db) {
  const maskfarm::Database d(db.string(), maskfarm::Database::Mode::kReadOnly);
  for (const auto& s : d.Sequences()) {
    if (s.stage != maskfarm::SequenceStage::kLabelled) return false;
  }
  return true;
}

// Everything decided, without durations.
std::string Outcome(const fs::path& db) {
  const maskfarm::Database d(db.string(), maskfarm::Database::Mode::kReadOnly);
  std::string out;
  for (const auto& s : d.Sequences()) {
    for (const auto& r : d.Runs(s.name)) {
      out += maskfarm::RunKindName(r.kind) + r.item + std::to_string(r.repetition) + " " +
             std::to_string(r.score) + "\n";
    }
    if (auto label = d.FindLabel(s.name)) out += label->mask + "\n";
  }
  return out;
}

double RunSeconds(const fs::path& db) {
  const maskfarm::Database d(db.string(), maskfarm::Database::Mode::kReadOnly);
  double total = 0;
  for (const auto& s : d.Sequences()) {
    for (const auto& r : d.Runs(s.name)) total += r.seconds;
  }
  return total;
}

struct ShardedTimes {
  double wall = 0, merge_and_advance = 0, shard_fixed = 0;
  int cycles = 0;
};

// Runs `arguments` and returns its wall time.
double Timed(const Bench& b, const std::string& arguments) {
  const auto start = std::chrono::steady_clock::now();
  b.Run(arguments);
  return Seconds(start);
}

ShardedTimes Sharded(const Bench& b, int shards, int jobs) {
  b.Fresh("sharded.sqlite");
  const std::string main = (b.dir / "sharded.sqlite").string();
  ShardedTimes t;
  const auto start = std::chrono::steady_clock::now();
  t.merge_and_advance += Timed(b, b.Annotate("sharded.sqlite", "--no-runs"));
  for (; !Labelled(main); ++t.cycles) {
    std::string files;
    for (int i = 0; i < shards; ++i) {
      const std::string shard = (b.dir / ("shard-" + std::to_string(i) + ".sqlite")).string();
      for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(shard + suffix);
      const double wall = Timed(b, "annotate " + b.Dataset() + " --config " + b.Config() + " --cache " +
                                       (b.dir / "cache").string() + " --from " + main + " --shard " +
                                       std::to_string(i) + "/" + std::to_string(shards) + " --db " +
                                       shard + " --jobs " + std::to_string(jobs));
      t.shard_fixed += wall - RunSeconds(shard) / jobs;
      files += " --merge " + shard;
    }
    // The step between cycles, as the Slurm step runs it: merge and advance in one process.
    t.merge_and_advance += Timed(b, b.Annotate("sharded.sqlite", "--no-runs" + files));
  }
  t.wall = Seconds(start);
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  Bench b{argc > 1 ? argv[1] : MASKFARM_BINARY, fs::temp_directory_path() / "maskfarm_shard_bench"};
  fs::create_directories(b.dir / "dataset");
  if (!fs::exists(b.dir / "dataset" / "late-mover" / "synth.json")) {
    const std::string synth = b.maskfarm + " synth --scenario late-mover --seed 1 --force --out " +
                              (b.dir / "dataset" / "late-mover").string() + " 2>/dev/null";
    if (std::system(synth.c_str()) != 0) return 1;
  }
  std::ofstream(b.dir / "farm.json") << R"({"samples": 60, "runs": 3, "k0": 25, "k1": 25, "seed": 1})";
  const int jobs = 2;
  b.Fresh("plain.sqlite");
  b.Run(b.Annotate("plain.sqlite", "--jobs 2"));  // warm-up: the feature cache and the page cache
  b.Fresh("plain.sqlite");
  const double plain = Timed(b, b.Annotate("plain.sqlite", "--jobs 2"));
  const double slam = RunSeconds(b.dir / "plain.sqlite") / jobs;
  const std::string expected = Outcome(b.dir / "plain.sqlite");
  std::printf("shards, plain annotate: %.2f s wall, SLAM time %.2f s (runs' durations / %d jobs)\n",
              plain, slam, jobs);
  for (int shards : {1, 2, 4}) {
    const ShardedTimes t = Sharded(b, shards, jobs);
    const double slam_sharded = RunSeconds(b.dir / "sharded.sqlite") / jobs;
    const double overhead = (slam_sharded - slam + t.merge_and_advance) / slam;
    std::printf("shards, %d shard(s), %d cycles: SLAM time %+.1f %%, merge and advance %.1f %% -> "
                "sharding and merging %.1f %% %s; shard start-up and tail %.1f %%; end to end "
                "%.2f s (%+.1f %%); %s\n",
                shards, t.cycles, 100.0 * (slam_sharded - slam) / slam, 100.0 * t.merge_and_advance / slam,
                100.0 * overhead, overhead < 0.03 ? "(within target)" : "(MISSES target < 3 %)",
                100.0 * t.shard_fixed / slam, t.wall, 100.0 * (t.wall - plain) / plain,
                Outcome(b.dir / "sharded.sqlite") == expected ? "runs and label identical to the plain job"
                                                              : "DIFFERENT from the plain job");
  }
  return 0;
}
