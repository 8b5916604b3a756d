#pragma once
// Synthetic sequences for the tests, rendered once per build tree by make_test_data.sh (a CTest
// fixture), or here on demand when a test binary runs on its own.

#include "synth/scenarios.h"
#include "synth/sequence_writer.h"

#include <filesystem>
#include <string>

inline std::string SyntheticSequence(const std::string& scenario, const std::string& mode) {
  const std::filesystem::path dir =
      std::filesystem::path(MASKFARM_TEST_DATA_DIR) / (scenario + "-" + mode);
  if (!std::filesystem::exists(dir / "synth.json")) {
    maskfarm::synth::ScenarioOptions options;
    options.name = scenario;
    options.seed = 1;
    options.mode = maskfarm::ParseSensorMode(mode);
    maskfarm::synth::WriteSequence(maskfarm::synth::BuildScenario(options), dir.string(), {true});
  }
  return dir.string();
}

// A short, small sequence for tests of the farm's mechanics (90 frames at 320x240).
inline std::string SmallSequence(const std::string& scenario) {
  const std::filesystem::path dir =
      std::filesystem::path(MASKFARM_TEST_DATA_DIR) / "small" / scenario;
  if (!std::filesystem::exists(dir / "synth.json")) {
    maskfarm::synth::ScenarioOptions options;
    options.name = scenario;
    options.seed = 2;
    options.frames = 90;
    options.width = 320;
    options.height = 240;
    maskfarm::synth::WriteSequence(maskfarm::synth::BuildScenario(options), dir.string(), {true});
  }
  return dir.string();
}
