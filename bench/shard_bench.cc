// What sharding costs: one sequence at the demo's size (300 frames at 640x480, 60 samples x 3
// runs, k0 = k1 = 25) annotated plainly, then split into 1, 2 and 4 shards run one after another
// on this machine (each shard with every core), cycle by cycle as `maskfarm slurm` runs them:
// shards, then the step (merge, advance, and the rounds shorter than --step-seconds done in the
// step itself). Twice: with maskfarm slurm's default cycle cost (60 s: on this size, only the
// samples go to shards) and with 0 (every round goes to shards). Printed, as shares of the plain
// job's SLAM time (the sum of its runs' durations / jobs):
//   - SLAM time: the sharded runs' durations against the plain ones' (does sharding make runs
//     dearer? Mostly the machine's noise: the runs are the same);
//   - steps and shards beyond their runs: their wall time minus their runs' durations / jobs
//     (process and worker start-up, hashing the data, merging, planning, the tail of the runs);
//   - sharding and merging: the whole sharded wall time outside SLAM runs, minus the plain job's
//     wall time outside its runs. Target < 3 %;
//   - end to end: the sequential wall time against the plain job's.
// The sharded databases must equal the plain one run for run.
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
  double wall = 0;        // the whole sequence of shards and steps
  double step_wall = 0;   // the steps (merge, advance, and the short rounds they do)
  double shard_wall = 0;  // the shards
  double shard_runs = 0;  // the shards' runs' durations
  int cycles = 0;
};

// Runs `arguments` and returns its wall time.
double Timed(const Bench& b, const std::string& arguments) {
  const auto start = std::chrono::steady_clock::now();
  b.Run(arguments);
  return Seconds(start);
}

// The step as `maskfarm slurm` writes it: merge the cycle's shards (none at first) and advance,
// doing itself the rounds shorter than `step_seconds`.
double Step(const Bench& b, const std::string& files, double step_seconds, int jobs) {
  return Timed(b, b.Annotate("sharded.sqlite", "--no-runs --step-seconds " + std::to_string(step_seconds) +
                                                   " --jobs " + std::to_string(jobs) + files));
}

ShardedTimes Sharded(const Bench& b, int shards, int jobs, double step_seconds) {
  b.Fresh("sharded.sqlite");
  const std::string main = (b.dir / "sharded.sqlite").string();
  ShardedTimes t;
  const auto start = std::chrono::steady_clock::now();
  t.step_wall += Step(b, "", step_seconds, jobs);
  for (; !Labelled(main); ++t.cycles) {
    std::string files;
    for (int i = 0; i < shards; ++i) {
      const std::string shard = (b.dir / ("shard-" + std::to_string(i) + ".sqlite")).string();
      for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(shard + suffix);
      t.shard_wall += Timed(b, "annotate " + b.Dataset() + " --config " + b.Config() + " --cache " +
                                   (b.dir / "cache").string() + " --from " + main + " --shard " +
                                   std::to_string(i) + "/" + std::to_string(shards) + " --db " + shard +
                                   " --jobs " + std::to_string(jobs));
      t.shard_runs += RunSeconds(shard);
      files += " --merge " + shard;
    }
    t.step_wall += Step(b, files, step_seconds, jobs);
  }
  t.wall = Seconds(start);
  return t;
}

void PrintSharded(const Bench& b, int shards, int jobs, double step_seconds, double plain_wall,
                  double plain_slam, const std::string& expected) {
  const ShardedTimes t = Sharded(b, shards, jobs, step_seconds);
  const double slam = RunSeconds(b.dir / "sharded.sqlite") / jobs;
  const double step_runs = slam - t.shard_runs / jobs;
  // Wall time that is not SLAM runs, beyond what the plain job spends outside its runs.
  const double overhead = (t.wall - slam) - (plain_wall - plain_slam);
  std::printf("shards, %d shard(s), step-seconds %g: %d cycle(s), %.0f %% of the runs in shards; "
              "SLAM time %+.1f %%; steps %.1f %% and shards %.1f %% beyond their runs -> sharding and "
              "merging %.1f %% %s; end to end %.2f s (%+.1f %%); %s\n",
              shards, step_seconds, t.cycles, 100.0 * t.shard_runs / jobs / slam,
              100.0 * (slam - plain_slam) / plain_slam, 100.0 * (t.step_wall - step_runs) / plain_slam,
              100.0 * (t.shard_wall - t.shard_runs / jobs) / plain_slam, 100.0 * overhead / plain_slam,
              overhead < 0.03 * plain_slam ? "(within target < 3 %)" : "(MISSES target < 3 %)", t.wall,
              100.0 * (t.wall - plain_wall) / plain_wall,
              Outcome(b.dir / "sharded.sqlite") == expected ? "runs and label identical to the plain job"
                                                            : "DIFFERENT from the plain job");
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
  // 60 s: maskfarm slurm's default cycle cost; 0: every round in shards (13 cycles).
  for (double step_seconds : {60.0, 0.0}) {
    for (int shards : {1, 2, 4}) PrintSharded(b, shards, jobs, step_seconds, plain, slam, expected);
  }
  return 0;
}
