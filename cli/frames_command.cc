#include "cli/command_line.h"
#include "dataset/sequence_reader.h"
#include "results/training_frames.h"

#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

// A sequence's frames as the export's rows, for a program that needs the files without a
// database: training/predict.py reads a sequence it never saw through this.
int FramesCommand(const std::vector<std::string>& args) {
  po::options_description options("frames options");
  options.add_options()
      ("sequence", po::value<std::string>()->required(), "one sequence folder")
      ("classes", po::value<std::string>(), "the column order, comma-separated (default: the sequence's own)");
  po::positional_options_description positional;
  positional.add("sequence", 1);
  return RunCommand("frames", "SEQUENCE [--classes a,b]", options, args,
                    [](const po::variables_map& v) {
                      const Sequence sequence = ReadSequence(v["sequence"].as<std::string>());
                      const std::vector<std::string> classes =
                          v.count("classes") ? SplitNames("classes", v["classes"].as<std::string>()) : sequence.classes;
                      const TrainingFrames frames = ReadTrainingFrames(sequence, classes);
                      std::vector<std::string> names;
                      for (const ExportedClass& c : frames.classes) names.push_back(c.name);
                      const nlohmann::json out = {{"sequence", sequence.root},
                                                  {"classes", names},
                                                  {"sequence_classes", sequence.classes},
                                                  {"class_info", ClassInfoJson(frames)},
                                                  {"camera", CameraJson(frames)},
                                                  {"frames", FrameRowsJson(frames)}};
                      std::cout << out.dump(1) << "\n";
                      return kExitOk;
                    }, &positional);
}

}  // namespace maskfarm
