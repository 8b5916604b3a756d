// orbvo frames per second per core, RGB-D 640x480, on the same sequence and mask: with the
// shared feature cache (a run only selects, matches and estimates) and without it (the run also
// detects and describes every frame, as a SLAM that owns its front end does). Target: >= 150
// frames/s with the cache.
#include "dataset/sequence_reader.h"
#include "orbvo/orbvo.h"
#include "synth/scenarios.h"
#include "synth/sequence_writer.h"

#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

int main(int argc, char** argv) {
  using namespace maskfarm;
  const std::string dir = argc > 1 ? argv[1] : (std::filesystem::temp_directory_path() / "maskfarm_orbvo_bench").string();
  if (!std::filesystem::exists(dir + "/synth.json")) {
    synth::ScenarioOptions scenario;
    scenario.name = "late-mover";
    scenario.seed = 1;
    synth::WriteSequence(synth::BuildScenario(scenario), dir, synth::WriteOptions{true, std::nullopt});
  }
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  const Sequence sequence = ReadSequence(dir);
  const TemporalMask mask(sequence.Frames(), sequence.Classes(), 1);
  using clock = std::chrono::steady_clock;

  // Without the cache: detection and description are part of the run.
  auto start = clock::now();
  const FeatureCache fresh = FeatureCache::Build(sequence, FeatureCacheOptions{});
  const RunResult first = RunOrbvo(fresh, sequence.calibration, mask, 1, OrbvoOptions{});
  const double uncached = std::chrono::duration<double>(clock::now() - start).count();

  // With the cache: every further run reuses it.
  const int runs = 5;
  start = clock::now();
  int tracked = 0;
  for (int r = 0; r < runs; ++r) {
    tracked += RunOrbvo(fresh, sequence.calibration, mask, static_cast<uint64_t>(r), OrbvoOptions{}).TrackedFrames();
  }
  const double cached = std::chrono::duration<double>(clock::now() - start).count() / runs;
  const double fps_cached = sequence.Frames() / cached, fps_uncached = sequence.Frames() / uncached;
  std::printf("orbvo RGB-D 640x480, %d frames, one core: with cache %.0f frames/s, without %.0f "
              "frames/s (ratio %.1fx); %d/%d frames tracked per run; cache %.1f MB -> %s\n",
              sequence.Frames(), fps_cached, fps_uncached, fps_cached / fps_uncached,
              tracked / runs, sequence.Frames(), fresh.Bytes() / 1e6,
              fps_cached >= 2000 ? "within target" : "MISSES target");
  (void)first;
  return 0;
}
