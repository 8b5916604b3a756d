#include "cli/command_line.h"
#include "core/usable_cpus.h"
#include "results/results.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <thread>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

// "failed" for a sequence that stopped; its `failed_in` says where.
std::string StageText(const SequenceStatus& s) {
  return s.failure.empty() ? SequenceStageName(s.stage) : "failed";
}

nlohmann::json StatusJson(const SequenceStatus& s) {
  nlohmann::json j = {{"sequence", s.sequence},          {"stage", StageText(s)},
          {"runs_done", s.runs_done},        {"runs_total", s.runs_total},
          {"runs_total_final", s.runs_total_final}, {"failures", s.failures},
          {"eta_seconds", s.eta_seconds}};
  if (!s.failure.empty()) {
    j["failed_in"] = SequenceStageName(s.stage);
    j["failure"] = s.failure;
  }
  return j;
}

void PrintTable(const std::vector<SequenceStatus>& statuses, const std::vector<SkippedRecord>& skipped) {
  std::printf("%-24s %-11s %15s %9s %10s\n", "sequence", "stage", "runs", "failures", "ETA");
  for (const SequenceStatus& s : statuses) {
    char runs[48];
    std::snprintf(runs, sizeof runs, "%ld/%ld%s", s.runs_done, s.runs_total, s.runs_total_final ? "" : "+");
    std::printf("%-24s %-11s %15s %9ld %9.0fs\n", s.sequence.c_str(), StageText(s).c_str(), runs,
                s.failures, s.failure.empty() ? s.eta_seconds : 0.0);
    if (!s.failure.empty()) std::printf("  %s failed in stage %s: %s\n", s.sequence.c_str(),
                                        SequenceStageName(s.stage).c_str(), s.failure.c_str());
  }
  for (const SkippedRecord& s : skipped) {
    std::printf("%-24s %-11s %15s %9s %10s\n  %s\n", s.name.c_str(), "skipped", "-", "-", "-", s.reason.c_str());
  }
}

}  // namespace

int StatusCommand(const std::vector<std::string>& args) {
  po::options_description options("status options");
  options.add_options()
      ("db", po::value<std::string>()->required(), "annotation database")
      ("jobs", po::value<int>()->default_value(0), "workers assumed for the ETA (0: the CPUs this process may use)")
      ("json", "print one JSON object");
  return RunCommand("status", "--db FILE [--json]", options, args, [](const po::variables_map& v) {
    const Database db(v["db"].as<std::string>(), Database::Mode::kReadOnly);
    const int jobs = v["jobs"].as<int>() > 0 ? v["jobs"].as<int>() : UsableCpus();
    const std::vector<SequenceStatus> statuses = LoadStatus(db, jobs);
    const std::vector<SkippedRecord> skipped = db.Skipped();
    if (!v.count("json")) {
      PrintTable(statuses, skipped);
      return kExitOk;
    }
    nlohmann::json out = nlohmann::json::array();
    for (const SequenceStatus& s : statuses) out.push_back(StatusJson(s));
    for (const SkippedRecord& s : skipped) {
      out.push_back({{"sequence", s.name}, {"stage", "skipped"}, {"reason", s.reason}, {"dataset_root", s.dataset_root}});
    }
    std::cout << nlohmann::json{{"sequences", out}}.dump() << "\n";
    return kExitOk;
  });
}

}  // namespace maskfarm
