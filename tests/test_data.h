#pragma once
// Synthetic sequences for the tests, rendered once per build tree by make_test_data.sh (a CTest
// fixture), or here on demand when a test binary runs on its own. On demand, nothing is replaced:
// two tests rendering the same sequence at once both end with the one that was moved into place.

#include "synth/scenarios.h"
#include "synth/sequence_writer.h"

#include <filesystem>
#include <string>

// Renders `options` into `dir` unless it is there; another process may finish it first.
inline void RenderOnce(const maskfarm::synth::ScenarioOptions& options, const std::filesystem::path& dir) {
  if (std::filesystem::exists(dir / "synth.json")) return;
  try {
    maskfarm::synth::WriteSequence(maskfarm::synth::BuildScenario(options), dir.string(), {false});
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
