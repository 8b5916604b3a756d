#pragma once
// Synthetic sequences for the tests, rendered once per build tree by make_test_data.sh (a CTest
// fixture), or here on demand when a test binary runs on its own. On demand, nothing is replaced:
// two tests rendering the same sequence at once both end with the one that was moved into place.

#include "synth/scenarios.h"
#include "synth/sequence_writer.h"

#include <filesystem>
#include <string>

// Renders `options` into `dir` unless it is there; another process may finish it first.
inline void RenderOnce(const maskfarm::synth::ScenarioOptions& options, const std::filesystem::path& dir,
                       const maskfarm::synth::WriteOptions& write = {}) {
  if (std::filesystem::exists(dir / "synth.json")) return;
  try {
    maskfarm::synth::WriteSequence(maskfarm::synth::BuildScenario(options), dir.string(), write);
  } catch (const std::runtime_error&) {
    if (!std::filesystem::exists(dir / "synth.json")) throw;
  }
}

inline std::string SyntheticSequence(const std::string& scenario, const std::string& mode) {
  const std::filesystem::path dir =
      std::filesystem::path(MASKFARM_TEST_DATA_DIR) / (scenario + "-" + mode);
  maskfarm::synth::ScenarioOptions options;
  options.name = scenario;
  options.seed = 1;
  options.mode = maskfarm::ParseSensorMode(mode);
  RenderOnce(options, dir);
  return dir.string();
}

// A short, small sequence for tests of the farm's mechanics (90 frames at 320x240).
inline std::string SmallSequence(const std::string& scenario) {
  const std::filesystem::path dir =
      std::filesystem::path(MASKFARM_TEST_DATA_DIR) / "small" / scenario;
  maskfarm::synth::ScenarioOptions options;
  options.name = scenario;
  options.seed = 2;
  options.frames = 90;
  options.width = 320;
  options.height = 240;
  RenderOnce(options, dir);
  return dir.string();
}

// The EuRoC-layout twin of SyntheticSequence("static", ...): the same scene, as a grey unrectified
// pair with lens distortion, motion blur and exposure changes, ground truth of the body.
inline std::string StaticEurocSequence() {
  const std::filesystem::path dir = std::filesystem::path(MASKFARM_TEST_DATA_DIR) / "static-euroc";
  maskfarm::synth::ScenarioOptions options;
  options.name = "static";
  options.seed = 1;
  maskfarm::synth::WriteOptions write;
  write.euroc = maskfarm::synth::EurocOptions{};
  write.euroc->degrade = true;
  RenderOnce(options, dir, write);
  return dir.string();
}

// A short EuRoC-layout sequence for the farm (90 frames at 320x240, no degradations).
inline std::string SmallEurocSequence() {
  const std::filesystem::path dir = std::filesystem::path(MASKFARM_TEST_DATA_DIR) / "small" / "late-mover-euroc";
  maskfarm::synth::ScenarioOptions options;
  options.name = "late-mover";
  options.seed = 2;
  options.frames = 90;
  options.width = 320;
  options.height = 240;
  maskfarm::synth::WriteOptions write;
  write.euroc = maskfarm::synth::EurocOptions{};
  RenderOnce(options, dir, write);
  return dir.string();
}


// A sequence of ../shared/refdata/orbslam2_scores, rendered as there (120 frames, RGB-D 640x480):
// the scenes real ORB-SLAM2 was run on, where what orbvo does can be held against what it did.
inline std::string OrbSlam2ScoredSequence(const std::string& scenario, int seed) {
  const std::filesystem::path dir =
      std::filesystem::path(MASKFARM_TEST_DATA_DIR) / "orbslam2-scored" / (scenario + "-" + std::to_string(seed));
  maskfarm::synth::ScenarioOptions options;
  options.name = scenario;
  options.seed = static_cast<uint64_t>(seed);
  options.frames = 120;
  RenderOnce(options, dir);
  return dir.string();
}
