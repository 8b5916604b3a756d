#include "cli/command_line.h"
#include "sampler/sample_space.h"

#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

int CountCommand(const std::vector<std::string>& args) {
  po::options_description options("count options");
  options.add_options()
      ("length", po::value<int>()->required(), "l, the number of frames")
      ("k0", po::value<int>()->required(), "minimum length of a run of 0s (keep)")
      ("k1", po::value<int>()->required(), "minimum length of a run of 1s (mask)");
  return RunCommand("count", "--length L --k0 A --k1 B", options, args,
                    [](const po::variables_map& v) {
                      const BigInt count = CountTemporalMasks(
                          v["length"].as<int>(), v["k0"].as<int>(), v["k1"].as<int>());
                      std::cout << count << "\n";
                      return kExitOk;
                    });
}

}  // namespace maskfarm
