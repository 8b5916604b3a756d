#pragma once
// The embedded default dataset: short dynamic sequences, each isolating one failure mode of masking
// decisions from the paper (see docs/dataset.md for the scenarios and their parameter ranges).

#include "synth/scene.h"

#include <cstdint>
#include <string>
#include <vector>

namespace maskfarm::synth {

struct ScenarioOptions {
  std::string name = "inversion";
  uint64_t seed = 0;
  int frames = 300;
  int width = 640;
  int height = 480;
  SensorMode mode = SensorMode::kRgbd;

  void Check() const;  // throws std::invalid_argument: unknown scenario, < 60 frames, tiny images
};

// inversion, static-dominant, late-mover, late-mover-near, two-class, static-start, and static
// (nothing moves)
const std::vector<std::string>& ScenarioNames();

Scene BuildScenario(const ScenarioOptions& options);

}  // namespace maskfarm::synth
