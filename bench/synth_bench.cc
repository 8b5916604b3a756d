// Rendering benchmark: 300 frames at 640x480 of each scenario, ray casting only (no PNG
// encoding), on one core. Target: well under 10 s per sequence.
#include "synth/renderer.h"
#include "synth/scenarios.h"

#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>

int main() {
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  for (const std::string& name : maskfarm::synth::ScenarioNames()) {
    maskfarm::synth::ScenarioOptions options;
    options.name = name;
    options.seed = 1;
    const auto start = std::chrono::steady_clock::now();
    const maskfarm::synth::Scene scene = maskfarm::synth::BuildScenario(options);
    double checksum = 0;
    for (int f = 0; f < scene.Frames(); ++f) checksum += maskfarm::synth::RenderView(scene, f).depth.at<float>(240, 320);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("synth %-16s 300 frames 640x480, one core: %.2f s (%.1f frames/s) %s [checksum %.3f]\n",
                name.c_str(), seconds, scene.Frames() / seconds,
                seconds < 10.0 ? "within target" : "MISSES target", checksum);
  }
  return 0;
}
