#include "annotator/annotation_job.h"
#include "cli/command_line.h"

#include <iostream>
#include <sstream>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

}  // namespace

int AnnotateCommand(const std::vector<std::string>& args) {
  po::options_description options("annotate options");
  options.add_options()
      ("dataset", po::value<std::string>()->required(), "dataset folder (or one sequence)")
      ("db", po::value<std::string>()->required(), "SQLite database to write (created, or resumed)")
      ("config", po::value<std::string>(), "farm config JSON (see `maskfarm config --print-default`)")
      ("jobs", po::value<int>()->default_value(0), "worker processes (0: one per core)")
      ("sequences", po::value<std::string>(), "only these sequences, comma-separated")
      ("redo", po::value<std::string>(), "annotate these sequences again from scratch, comma-separated")
      ("quiet", "no progress on stderr");
  po::positional_options_description positional;
  positional.add("dataset", 1);
  return RunCommand("annotate", "DATASET --db LABELS.sqlite [--config FARM.json] [--jobs N]", options,
                    args, [](const po::variables_map& v) {
                      AnnotateOptions a;
                      a.dataset = v["dataset"].as<std::string>();
                      a.database = v["db"].as<std::string>();
                      if (v.count("config")) a.config = FarmConfig::FromFile(v["config"].as<std::string>());
                      a.jobs = v["jobs"].as<int>();
                      if (a.jobs < 0) throw std::invalid_argument("--jobs must be >= 0");
                      if (v.count("sequences")) a.sequences = SplitCommas(v["sequences"].as<std::string>());
                      if (v.count("redo")) {
                        for (const auto& s : SplitCommas(v["redo"].as<std::string>())) a.redo.insert(s);
                      }
                      a.progress = !v.count("quiet");
                      Annotate(a);
                      return kExitOk;
                    }, &positional);
}

int ConfigCommand(const std::vector<std::string>& args) {
  po::options_description options("config options");
  options.add_options()
      ("print-default", "print the default farm config (JSON)")
      ("check", po::value<std::string>(), "check a config file; print it with the defaults filled in");
  return RunCommand("config", "--print-default | --check FARM.json", options, args,
                    [](const po::variables_map& v) {
                      if (v.count("check")) {
                        std::cout << FarmConfig::FromFile(v["check"].as<std::string>()).ToJson().dump(2) << "\n";
                      } else if (v.count("print-default")) {
                        std::cout << FarmConfig().ToJson().dump(2) << "\n";
                      } else {
                        throw po::error("give --print-default or --check FILE");
                      }
                      return kExitOk;
                    });
}

}  // namespace maskfarm
