// The farm's own overhead and its scaling: `maskfarm annotate` on a synthetic sequence with 1 and
// with 2 workers. Overhead = 1 - (sum of the runs' times / jobs) / wall time: what the coordinator,
// the process plumbing and the database cost on top of the SLAM runs. Targets: overhead < 5 %,
// 2-job speed-up >= 1.8x.
#include "db/database.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

double Annotate(const std::string& maskfarm, const fs::path& dir, int jobs, const std::string& extra) {
  const std::string command = maskfarm + " annotate " + (dir / "dataset").string() + " --db " +
                              (dir / "bench.sqlite").string() + " --config " + (dir / "farm.json").string() +
                              " --jobs " + std::to_string(jobs) + " --quiet " + extra;
  const auto start = std::chrono::steady_clock::now();
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "farm_bench: failed: %s\n", command.c_str());
    std::exit(1);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double RunSeconds(const fs::path& db) {
  const maskfarm::Database database(db.string(), maskfarm::Database::Mode::kReadOnly);
  double total = 0;
  for (const auto& s : database.Sequences())
    for (const auto& r : database.Runs(s.name)) total += r.seconds;
  return total;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string maskfarm = argc > 1 ? argv[1] : MASKFARM_BINARY;
  const fs::path dir = fs::temp_directory_path() / "maskfarm_farm_bench";
  fs::create_directories(dir / "dataset");
  if (!fs::exists(dir / "dataset" / "late-mover" / "synth.json")) {
    const std::string synth = maskfarm + " synth --scenario late-mover --seed 1 --force --out " +
                              (dir / "dataset" / "late-mover").string() + " 2>/dev/null";
    if (std::system(synth.c_str()) != 0) return 1;
  }
  // A fifth of the paper's 200 x 10 runs per sequence: enough that stage barriers amortise as
  // they do in a real annotation.
  std::ofstream(dir / "farm.json") << R"({"samples": 100, "runs": 4, "seed": 1})";
  fs::remove(dir / "bench.sqlite");
  Annotate(maskfarm, dir, 2, "");  // warm-up: builds the feature cache, fills the page cache

  double wall[3] = {0, 0, 0}, runs[3] = {0, 0, 0};
  for (int jobs : {1, 2}) {
    // A fresh database, the derived files kept (--redo would rebuild the feature cache too).
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(dir / ("bench.sqlite" + std::string(suffix)));
    wall[jobs] = Annotate(maskfarm, dir, jobs, "");
    runs[jobs] = RunSeconds(dir / "bench.sqlite");
  }
  const maskfarm::Database db((dir / "bench.sqlite").string(), maskfarm::Database::Mode::kReadOnly);
  const size_t count = db.Runs("late-mover").size();
  for (int jobs : {1, 2}) {
    const double overhead = 1.0 - (runs[jobs] / jobs) / wall[jobs];
    std::printf("farm, %d job(s): %zu runs in %.2f s wall, runs sum %.2f s -> overhead %.1f %% %s\n",
                jobs, count, wall[jobs], runs[jobs], 100.0 * overhead,
                overhead < 0.05 ? "(within target)" : "(MISSES target < 5 %)");
  }
  const double speedup = wall[1] / wall[2];
  std::printf("farm, 1 -> 2 jobs: speed-up %.2fx %s\n", speedup,
              speedup >= 1.8 ? "(within target)" : "(MISSES target >= 1.8x)");
  return 0;
}
