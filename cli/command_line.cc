#include "cli/command_line.h"

#include "core/usage_error.h"
#include "dataset/sequence_check.h"

#include <iostream>
#include <sstream>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

std::string GlobalUsage() {
  std::ostringstream out;
  out << "usage: maskfarm <command> [options]\n"
         "       maskfarm --help | --version\n\n"
         "commands:\n";
  for (const Command& c : Commands()) {
    out << "  " << c.name << std::string(c.name.size() < 10 ? 10 - c.name.size() : 1, ' ')
        << c.summary << "\n";
  }
  out << "\n'maskfarm help <command>' (or 'maskfarm <command> --help') describes a command's options.\n"
         "Exit codes: 0 success, 1 the command failed (its input, a sequence it refused), 2 usage error.\n";
  return out.str();
}

}  // namespace

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"count", "print |E(l, k0, k1)|, the number of valid temporal masks", CountCommand},
      {"sample", "draw temporal masks uniformly from E(l, k0, k1)^p", SampleCommand},
      {"synth", "render a synthetic dynamic sequence (the embedded default dataset)", SynthCommand},
      {"slam", "run the embedded SLAM (orbvo) on a sequence, with or without masks", SlamCommand},
      {"eval", "ATE, tracking rate and USM of a trajectory against ground truth", EvalCommand},
      {"check", "check a dataset before annotating: frames, masks, calibration, ground truth", CheckCommand},
      {"annotate", "label a dataset: sample, run, aggregate, select (resumable, into SQLite)", AnnotateCommand},
      {"merge", "merge shard databases into the main one (checked, one transaction)", MergeCommand},
      {"slurm", "annotate on a Slurm cluster: job arrays of shards, merged between stages", SlurmCommand},
      {"status", "per sequence: stage, runs done / total, failures, ETA", StatusCommand},
      {"export", "write the labels for training: JSON, CSV or NumPy", ExportCommand},
      {"frames", "a sequence's frames with their files and class masks, as JSON (for predict.py)", FramesCommand},
      {"report", "tables and pictures of labels against the never/always-mask baselines", ReportCommand},
      {"config", "print or check a farm config", ConfigCommand},
      {"worker", "(internal) the process SLAM runs execute in", WorkerCommand},
  };
  return commands;
}

std::vector<std::string> SplitNames(const std::string& option, const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    if (!part.empty()) parts.push_back(part);
  }
  if (parts.empty()) throw po::error("--" + option + " '" + text + "' names no sequence");
  return parts;
}

void AddCheckOptions(po::options_description& options) {
  options.add_options()
      ("min-gt-coverage", po::value<double>()->default_value(CheckOptions().min_groundtruth_coverage),
       "a sequence whose ground truth is within 0.02 s of a smaller share of its frames is unusable")
      ("allow-dropped-frames",
       "frames left out of the list (no depth near them) are a warning, not a problem (the export maps rows to list lines)");
}

CheckOptions CheckOptionsFrom(const po::variables_map& values) {
  CheckOptions check;
  check.min_groundtruth_coverage = values["min-gt-coverage"].as<double>();
  check.allow_dropped_frames = values.count("allow-dropped-frames") > 0;
  try {
    check.Check();
  } catch (const std::invalid_argument& e) {
    throw po::error(std::string("--min-gt-coverage: ") + e.what());
  }
  return check;
}

int RunCommand(const std::string& name, const std::string& synopsis,
               po::options_description options, const std::vector<std::string>& args,
               const std::function<int(const po::variables_map&)>& body,
               const po::positional_options_description* positional) {
  options.add_options()("help,h", "show this help");
  const std::string usage = "usage: maskfarm " + name + " " + synopsis + "\n";
  po::variables_map values;
  try {
    po::command_line_parser parser(args);
    parser.options(options);
    if (positional) parser.positional(*positional);
    po::store(parser.run(), values);
    if (values.count("help")) {
      std::cout << usage << "\n" << options;
      return kExitOk;
    }
    po::notify(values);
  } catch (const po::error& e) {
    std::cerr << "maskfarm " << name << ": error: " << e.what() << "\n" << usage << options;
    return kExitUsage;
  }
  try {
    return body(values);
  } catch (const po::error& e) {  // a usage error only the command can see
    std::cerr << "maskfarm " << name << ": error: " << e.what() << "\n" << usage << options;
    return kExitUsage;
  } catch (const UsageError& e) {  // a name the data does not hold: no need for the whole usage
    std::cerr << "maskfarm " << name << ": error: " << e.what() << "\n" << usage;
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "maskfarm " << name << ": error: " << e.what() << "\n";
    return kExitFailure;
  }
}

int MaskfarmMain(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  if (argc < 2) {
    std::cerr << "maskfarm: error: no command given\n" << GlobalUsage();
    return kExitUsage;
  }
  const std::string first = argv[1];
  if (first == "help" && argc > 2) {  // maskfarm help CMD: the command's --help
    for (const Command& c : Commands()) {
      if (c.name == argv[2]) return c.run({"--help"});
    }
    std::cerr << "maskfarm: error: unknown command '" << argv[2] << "'\n" << GlobalUsage();
    return kExitUsage;
  }
  if (first == "--help" || first == "-h" || first == "help") {
    std::cout << GlobalUsage();
    return kExitOk;
  }
  if (first == "--version") {
    std::cout << "maskfarm " << MASKFARM_VERSION << "\n";
    return kExitOk;
  }
  for (const Command& c : Commands()) {
    if (c.name == first) return c.run(std::vector<std::string>(argv + 2, argv + argc));
  }
  std::cerr << "maskfarm: error: unknown command '" << first << "'\n" << GlobalUsage();
  return kExitUsage;
}

}  // namespace maskfarm
