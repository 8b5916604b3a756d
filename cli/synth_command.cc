#include "cli/command_line.h"
#include "synth/scenarios.h"
#include "synth/sequence_writer.h"

#include <chrono>
#include <cstdio>
#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

std::pair<int, int> ParseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X')) {
    throw po::error("--size must look like 640x480, got '" + text + "'");
  }
  return {w, h};
}

}  // namespace

int SynthCommand(const std::vector<std::string>& args) {
  po::options_description options("synth options");
  options.add_options()
      ("out", po::value<std::string>()->required(), "sequence directory to write")
      ("scenario", po::value<std::string>()->required(),
       "inversion, static-dominant, late-mover, late-mover-near, two-class, static-start or static")
      ("seed", po::value<unsigned long long>()->default_value(0), "scene parameters and noise")
      ("frames", po::value<int>()->default_value(300), "number of frames (30 per second)")
      ("size", po::value<std::string>()->default_value("640x480"), "image size WxH")
      ("mode", po::value<std::string>()->default_value("rgbd"), "rgbd, stereo or mono")
      ("layout", po::value<std::string>()->default_value("tum"),
       "tum, or euroc: an EuRoC MAV folder (grey unrectified stereo pair with lens distortion, body-frame ground truth)")
      ("degrade", "euroc: add motion blur and exposure changes to the sensor noise")
      ("force", "replace an existing non-empty output directory")
      ("preview", po::value<std::string>(), "also write a PNG of the middle frame: image, masks, depth");
  return RunCommand(
      "synth", "--out DIR --scenario NAME --seed N [options]", options, args,
      [](const po::variables_map& v) {
        synth::ScenarioOptions scenario;
        scenario.name = v["scenario"].as<std::string>();
        scenario.seed = v["seed"].as<unsigned long long>();
        scenario.frames = v["frames"].as<int>();
        std::tie(scenario.width, scenario.height) = ParseSize(v["size"].as<std::string>());
        scenario.mode = ParseOption(v, "mode", ParseSensorMode);
        const auto start = std::chrono::steady_clock::now();
        const synth::Scene scene = synth::BuildScenario(scenario);
        synth::WriteOptions write;
        write.overwrite = v.count("force") > 0;
        const std::string layout = v["layout"].as<std::string>();
        if (layout != "tum" && layout != "euroc") throw po::invalid_option_value("--layout " + layout);
        if (v.count("degrade") && layout != "euroc") throw po::error("--degrade goes with --layout euroc");
        if (layout == "euroc") {
          write.euroc = synth::EurocOptions{};
          write.euroc->degrade = v.count("degrade") > 0;
        }
        synth::WriteSequence(scene, v["out"].as<std::string>(), write);
        if (v.count("preview")) {
          synth::WritePreviewPng(scene, scene.Frames() * 6 / 10, v["preview"].as<std::string>());
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cerr << "synth: " << scenario.name << " seed " << scenario.seed << ", "
                  << scene.Frames() << " frames " << scenario.width << "x" << scenario.height
                  << " " << (write.euroc ? std::string("EuRoC stereo") : SensorModeName(scenario.mode)) << " -> "
                  << v["out"].as<std::string>() << " in " << seconds << " s\n";
        return kExitOk;
      });
}

}  // namespace maskfarm
