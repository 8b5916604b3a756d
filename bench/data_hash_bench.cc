// The cost of a sequence's content identity (DataHash: every image, depth, mask and ground-truth
// byte) against the feature cache build it keys, on the demo's scenes (300 frames, 640x480, RGB-D),
// both on all cores. Target: the hash under 5 % of the build. Give sequence folders to measure
// those instead (e.g. build/demo/dataset/*).
#include "annotator/prepared_sequence.h"
#include "dataset/sequence_reader.h"
#include "orbvo/feature_cache.h"
#include "synth/scenarios.h"
#include "synth/sequence_writer.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace maskfarm;
  using clock = std::chrono::steady_clock;
  std::vector<std::string> dirs(argv + 1, argv + argc);
  if (dirs.empty()) {
    const std::string dir = (std::filesystem::temp_directory_path() / "maskfarm_hash_bench").string();
    if (!std::filesystem::exists(dir + "/synth.json")) {
      synth::ScenarioOptions scenario;
      scenario.name = "two-class";
      scenario.seed = 1;
      synth::WriteSequence(synth::BuildScenario(scenario), dir, synth::WriteOptions{true, std::nullopt});
    }
    dirs.push_back(dir);
  }
  double hash_total = 0, build_total = 0;
  for (const std::string& dir : dirs) {
    const Sequence sequence = ReadSequence(dir);
    auto start = clock::now();
    const std::string hash = DataHash(sequence);
    const double hash_s = std::chrono::duration<double>(clock::now() - start).count();
    FeatureCacheOptions options;
    options.mode = sequence.default_mode;
    start = clock::now();
    const FeatureCache cache = FeatureCache::Build(sequence, options);
    const double build_s = std::chrono::duration<double>(clock::now() - start).count();
    std::printf("%-40s %d frames: DataHash %.3f s (%s), feature cache %.3f s: %.1f %%\n",
                sequence.name.c_str(), sequence.Frames(), hash_s, hash.c_str(), build_s,
                100.0 * hash_s / build_s);
    hash_total += hash_s;
    build_total += build_s;
  }
  std::printf("all: DataHash %.3f s, feature cache %.3f s: %.1f %% (target < 5 %%)\n", hash_total,
              build_total, 100.0 * hash_total / build_total);
  return 0;
}
