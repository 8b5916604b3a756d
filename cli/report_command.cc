#include "cli/command_line.h"
#include "results/report.h"

#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

int ReportCommand(const std::vector<std::string>& args) {
  po::options_description options("report options");
  options.add_options()
      ("db", po::value<std::string>()->required(), "annotation database")
      ("out", po::value<std::string>()->required(), "folder for report.md and the pictures");
  return RunCommand("report", "--db FILE --out DIR", options, args, [](const po::variables_map& v) {
    const Database db(v["db"].as<std::string>(), Database::Mode::kReadOnly);
    std::cout << WriteReport(db, v["out"].as<std::string>());
    return kExitOk;
  });
}

}  // namespace maskfarm
