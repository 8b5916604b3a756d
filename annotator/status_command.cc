#include "annotator/command_line.h"
#include "annotator/results.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <thread>

namespace maskfarm {

namespace po = boost::program_options;

int StatusCommand(const std::vector<std::string>& args) {
  po::options_description options("status options");
  options.add_options()
      ("db", po::value<std::string>()->required(), "annotation database")
      ("jobs", po::value<int>()->default_value(0), "workers assumed for the ETA (0: cores)")
      ("json", "print one JSON object");
  return RunCommand("status", "--db FILE [--json]", options, args, [](const po::variables_map& v) {
    const Database db(v["db"].as<std::string>(), Database::Mode::kReadOnly);
    const int jobs = v["jobs"].as<int>() > 0 ? v["jobs"].as<int>()
                                             : static_cast<int>(std::thread::hardware_concurrency());
    nlohmann::json out = nlohmann::json::array();
    for (const SequenceRecord& s : db.Sequences()) {
      const SequenceResults r = LoadResults(db, s);
      const double per_run = r.runs_done ? r.run_seconds / r.runs_done : 0.0;
      const long remaining = s.stage == "labelled" ? 0 : std::max(0L, r.runs_total - r.runs_done);
      nlohmann::json j = {{"sequence", s.name}, {"stage", s.stage}, {"runs_done", r.runs_done},
                          {"runs_total", s.stage == "labelled" ? r.runs_done : r.runs_total},
                          {"runs_total_final", r.total_known || s.stage == "labelled"},
                          {"failures", r.failures}, {"eta_seconds", remaining * per_run / jobs}};
      out.push_back(j);
    }
    if (v.count("json")) {
      std::cout << nlohmann::json{{"sequences", out}}.dump() << "\n";
      return kExitOk;
    }
    std::printf("%-24s %-11s %15s %9s %10s\n", "sequence", "stage", "runs", "failures", "ETA");
    for (const auto& j : out) {
      char runs[48];
      std::snprintf(runs, sizeof runs, "%ld/%ld%s", j["runs_done"].get<long>(), j["runs_total"].get<long>(),
                    j["runs_total_final"].get<bool>() ? "" : "+");
      std::printf("%-24s %-11s %15s %9ld %9.0fs\n", j["sequence"].get<std::string>().c_str(),
                  j["stage"].get<std::string>().c_str(), runs, j["failures"].get<long>(),
                  j["eta_seconds"].get<double>());
    }
    return kExitOk;
  });
}

}  // namespace maskfarm
