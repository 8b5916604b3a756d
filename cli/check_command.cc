#include "cli/command_line.h"
#include "dataset/sequence_check.h"

#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

int CheckCommand(const std::vector<std::string>& args) {
  po::options_description options("check options");
  options.add_options()
      ("dataset", po::value<std::string>()->required(), "dataset folder (or one sequence)")
      ("sequences", po::value<std::string>(), "only these sequences, comma-separated")
      ("json", "one JSON document on stdout instead of the report");
  AddCheckOptions(options);
  po::positional_options_description positional;
  positional.add("dataset", 1);
  return RunCommand("check", "DATASET [--sequences a,b] [--json]", options, args,
                    [](const po::variables_map& v) {
                      const CheckOptions check = CheckOptionsFrom(v);
                      std::vector<std::string> names;
                      if (v.count("sequences")) names = SplitNames("sequences", v["sequences"].as<std::string>());
                      const DatasetScan scan = ScanDataset(v["dataset"].as<std::string>());
                      const std::vector<SequenceCheck> checks = CheckDataset(scan, names, check);
                      size_t unusable = 0;
                      for (const SequenceCheck& c : checks) unusable += !c.Usable();
                      if (v.count("json")) {
                        std::cout << CheckJson(checks, scan.warnings) << "\n";
                      } else {
                        for (const std::string& w : scan.warnings) std::cout << "warning: " << w << "\n";
                        for (const SequenceCheck& c : checks) std::cout << FormatCheck(c);
                        std::cout << checks.size() - unusable << " of " << checks.size() << " sequence(s) usable\n";
                      }
                      for (const SequenceCheck& c : checks) {
                        if (!c.Usable()) std::cerr << "check: " << Verdict(c) << "\n";
                      }
                      return unusable > 0 ? kExitFailure : kExitOk;
                    }, &positional);
}

}  // namespace maskfarm
