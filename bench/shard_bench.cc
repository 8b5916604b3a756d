// What sharding costs: one sequence at the demo's size (300 frames at 640x480, 60 samples x 3
// runs, k0 = k1 = 25) annotated plainly, then split into 1, 2 and 4 shards run one after another
// on this machine (each shard with every core), cycle by cycle as `maskfarm slurm` runs them:
// shards, merge, advance. Overhead = (sharded wall time - plain wall time) / plain wall time, the
// share of the SLAM time that sharding and merging add. Target < 3 %. The sharded databases must
// equal the plain one run for run.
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

// The sharded job: returns its wall time and its cycles.
std::pair<double, int> Sharded(const Bench& b, int shards) {
  b.Fresh("sharded.sqlite");
  const std::string main = (b.dir / "sharded.sqlite").string();
  const auto start = std::chrono::steady_clock::now();
  b.Run(b.Annotate("sharded.sqlite", "--no-runs"));
  int cycles = 0;
  for (; !Labelled(main); ++cycles) {
    std::string files;
    for (int i = 0; i < shards; ++i) {
      const std::string shard = (b.dir / ("shard-" + std::to_string(i) + ".sqlite")).string();
      for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(shard + suffix);
      b.Run("annotate " + b.Dataset() + " --config " + b.Config() + " --cache " +
            (b.dir / "cache").string() + " --from " + main + " --shard " + std::to_string(i) + "/" +
            std::to_string(shards) + " --db " + shard);
      files += " " + shard;
    }
    b.Run("merge " + main + files);
    b.Run(b.Annotate("sharded.sqlite", "--no-runs"));
  }
  return {Seconds(start), cycles};
}

}  // namespace

int main(int argc, char** argv) {
  Bench b{argc > 1 ? argv[1] : MASKFARM_BINARY, fs::temp_directory_path() / "maskfarm_shard_bench"};
  fs::create_directories(b.dir / "dataset");
  if (!fs::exists(b.dir / "dataset" / "late-mover" / "synth.json")) {
    b.Run("synth --scenario late-mover --seed 1 --force --out " + (b.dir / "dataset" / "late-mover").string());
  }
  std::ofstream(b.dir / "farm.json") << R"({"samples": 60, "runs": 3, "k0": 25, "k1": 25, "seed": 1})";
  b.Fresh("plain.sqlite");
  b.Run(b.Annotate("plain.sqlite"));  // warm-up: the feature cache and the page cache
  b.Fresh("plain.sqlite");
  const auto start = std::chrono::steady_clock::now();
  b.Run(b.Annotate("plain.sqlite"));
  const double plain = Seconds(start);
  const std::string expected = Outcome(b.dir / "plain.sqlite");
  std::printf("shards, plain annotate: %.2f s wall\n", plain);
  for (int shards : {1, 2, 4}) {
    const auto [wall, cycles] = Sharded(b, shards);
    const double overhead = (wall - plain) / plain;
    const bool same = Outcome(b.dir / "sharded.sqlite") == expected;
    std::printf("shards, %d shard(s): %d cycles, %.2f s wall -> overhead %.1f %% %s; %s\n", shards,
                cycles, wall, 100.0 * overhead, overhead < 0.03 ? "(within target)" : "(MISSES target < 3 %)",
                same ? "runs and label identical to the plain job" : "DIFFERENT from the plain job");
  }
  return 0;
}
