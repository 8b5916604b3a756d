// What an external SLAM costs beyond its tracking, on one synthetic sequence (90 frames at
// 320x240, RGB-D, 3 s of recording):
//   - time_scale: a SLAM that sleeps to the stamps (tests/sleeping_slam.pl, as ORB-SLAM2's
//     examples do) in real time against time_scale 30: wall time per run, and whether the runs
//     are the same;
//   - the server backend: `maskfarm slam` as one process per run (command backend) against one
//     server for every run (server backend): wall time per run, and the difference, which is the
//     per-run overhead the server saves (process start-up, reading the sequence view).
// Ratios come from the same run of the benchmark, on the same machine.
#include "dataset/sequence_reader.h"
#include "slam_runner/command_backend.h"
#include "slam_runner/server_backend.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;
using namespace maskfarm;

namespace {

const fs::path kDir = fs::temp_directory_path() / "maskfarm_external_bench";

CommandBackendOptions Options(const std::string& name, const std::string& command) {
  CommandBackendOptions o;
  o.command = command;
  o.work_dir = (kDir / name / "runs").string();
  o.view.cache_dir = (kDir / name / "masked").string();
  o.mode = SensorMode::kRgbd;
  return o;
}

// Seconds per run over `runs` runs (seeds 1..runs); `poses` gets the last run's tracked count.
double PerRun(SlamBackend& backend, const Sequence& sequence, int runs, std::string& fingerprint) {
  const TemporalMask none(sequence.Frames(), sequence.Classes(), 0);
  fingerprint.clear();
  const auto start = std::chrono::steady_clock::now();
  for (int seed = 1; seed <= runs; ++seed) {
    const RunResult run = backend.Run(sequence, none, static_cast<uint64_t>(seed));
    if (run.status != RunStatus::kOk) {
      std::fprintf(stderr, "external_bench: a %s run failed: %s\n", backend.Name().c_str(), run.log_tail.c_str());
      std::exit(1);
    }
    for (const auto& f : run.frames) fingerprint += f.tracked ? std::to_string(f.camera_to_world.translation().x()) : "-";
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / runs;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string binary = argc > 1 ? argv[1] : MASKFARM_BINARY;
  const fs::path sequence_dir = kDir / "inversion";
  if (!fs::exists(sequence_dir / "synth.json")) {
    const std::string synth = binary + " synth --scenario inversion --seed 2 --frames 90 --size 320x240 --force --out " +
                              sequence_dir.string() + " 2>/dev/null";
    if (std::system(synth.c_str()) != 0) return 1;
  }
  const Sequence sequence = ReadSequence(sequence_dir.string());
  std::string a, b;

  const std::string sleeping = "perl " + std::string(MASKFARM_SOURCE_DIR) + "/tests/sleeping_slam.pl {list} {output}";
  CommandBackend real_time(Options("sleep-1", sleeping));
  CommandBackendOptions scaled = Options("sleep-30", sleeping);
  scaled.view.time_scale = 30;
  CommandBackend compressed(scaled);
  const double slow = PerRun(real_time, sequence, 2, a), fast = PerRun(compressed, sequence, 2, b);
  std::printf("external, time_scale 30 against real time, a SLAM that sleeps to the stamps: %.3f s against "
              "%.3f s per run: %.1fx faster (target >= 5x); runs %s\n",
              fast, slow, slow / fast, a == b ? "identical" : "DIFFERENT");

  const int runs = 10;
  CommandBackend each(Options("each", binary + " slam --sequence {sequence} --out {output} --seed {seed} --mode rgbd"));
  ServerBackend server(Options("server", "exec " + binary + " slam --serve --mode rgbd"));
  PerRun(server, sequence, 1, b);  // the server's start-up, once per worker, is not per run
  const double per_process = PerRun(each, sequence, runs, a), served = PerRun(server, sequence, runs, b);
  std::printf("external, maskfarm slam over %d runs: one process per run %.3f s per run, one server %.3f s per "
              "run: %.1f ms less per run (%.0f %%); runs %s\n",
              runs, per_process, served, 1000 * (per_process - served), 100 * (per_process - served) / per_process,
              a == b ? "identical" : "DIFFERENT");
  return 0;
}
