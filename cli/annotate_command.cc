#include "annotator/annotation_job.h"
#include "annotator/shard_job.h"
#include "cli/command_line.h"
#include "core/usable_cpus.h"
#include "dataset/sequence_check.h"

#include <iostream>
#include <sstream>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

void PrintMerge(const std::vector<std::string>& shards, const MergeSummary& s) {
  std::cerr << "merge: " << shards.size() << " shard(s): " << s.added << " runs added, "
            << s.identical << " already held\n";
}

// The three kinds of annotate job: whole (the default), the step between cycles (--no-runs, with
// --merge), a shard (--shard with --from).
int RunAnnotate(const AnnotateOptions& a, const po::variables_map& v) {
  if (v.count("shard") != v.count("from")) throw po::error("--shard and --from go together");
  if (v.count("merge") && !a.no_runs) throw po::error("--merge goes with --no-runs");
  if (!v.count("shard")) {
    if (v.count("merge")) {  // one process for the step between cycles: merge, then advance
      const auto shards = v["merge"].as<std::vector<std::string>>();
      const MergeSummary merged = MergeShards(a.database, shards);
      if (a.progress) PrintMerge(shards, merged);
    }
    Annotate(a);
    return kExitOk;
  }
  if (a.no_runs || !a.redo.empty()) throw po::error("a shard does runs only: no --no-runs or --redo");
  const ShardOptions shard{a, v["from"].as<std::string>(), ParseOption(v, "shard", ShardSpec::Parse)};
  const long runs = AnnotateShard(shard);
  if (a.progress) {
    std::cerr << "annotate: shard " << v["shard"].as<std::string>() << ": " << runs << " runs in "
              << a.database << "\n";
  }
  return kExitOk;
}

}  // namespace

int AnnotateCommand(const std::vector<std::string>& args) {
  po::options_description options("annotate options");
  options.add_options()
      ("dataset", po::value<std::string>()->required(), "dataset folder (or one sequence)")
      ("db", po::value<std::string>()->required(), "SQLite database to write (created, or resumed)")
      ("config", po::value<std::string>(), "farm config JSON (see `maskfarm config --print-default`)")
      ("jobs", po::value<int>()->default_value(0), "worker processes (0: one per CPU this process may use: affinity, cgroup quota)")
      ("sequences", po::value<std::string>(), "only these sequences, comma-separated")
      ("redo", po::value<std::string>(), "annotate these sequences again from scratch, comma-separated")
      ("cache", po::value<std::string>(), "folder of the feature caches (default: beside the database)")
      ("no-runs", "advance the stages as far as the recorded runs allow; run no SLAM")
      ("step-seconds", po::value<double>()->default_value(0),
       "with --no-runs: still do a round of runs that takes at most this long here (by the recorded runs' median duration)")
      ("merge", po::value<std::vector<std::string>>()->composing(),
       "with --no-runs: first merge this shard database into --db (repeatable; as `maskfarm merge`)")
      ("shard", po::value<std::string>(), "I/N: do only shard I of the pending runs, into --db (needs --from)")
      ("from", po::value<std::string>(), "with --shard: the main database to read the plan from")
      ("quiet", "no progress on stderr");
  AddCheckOptions(options);  // a sequence they make unusable is skipped
  po::positional_options_description positional;
  positional.add("dataset", 1);
  return RunCommand("annotate",
                    "DATASET --db LABELS.sqlite [--config FARM.json] [--jobs N]\n"
                    "       maskfarm annotate DATASET --from MAIN.sqlite --shard I/N --db SHARD.sqlite [...]",
                    options,
                    args, [](const po::variables_map& v) {
                      AnnotateOptions a;
                      a.dataset = v["dataset"].as<std::string>();
                      a.database = v["db"].as<std::string>();
                      if (v.count("config")) a.config = FarmConfig::FromFile(v["config"].as<std::string>());
                      a.config_given = v.count("config") > 0;
                      a.jobs = v["jobs"].as<int>();
                      if (a.jobs < 0) throw po::error("--jobs must be >= 0");
                      if (a.jobs > UsableCpus() && !v.count("quiet")) {
                        std::cerr << "annotate: --jobs " << a.jobs << " on " << UsableCpus()
                                  << " usable CPU(s): the workers will share them (the same results, each run slower)\n";
                      }
                      if (v.count("sequences")) a.sequences = SplitNames("sequences", v["sequences"].as<std::string>());
                      if (v.count("redo")) {
                        for (const auto& s : SplitNames("redo", v["redo"].as<std::string>())) a.redo.insert(s);
                      }
                      a.progress = !v.count("quiet");
                      a.check = CheckOptionsFrom(v);
                      if (v.count("cache")) a.cache_dir = v["cache"].as<std::string>();
                      a.no_runs = v.count("no-runs") > 0;
                      a.step_seconds = v["step-seconds"].as<double>();
                      if (a.step_seconds < 0) throw po::error("--step-seconds must be >= 0");
                      if (a.step_seconds > 0 && !a.no_runs) throw po::error("--step-seconds goes with --no-runs");
                      return RunAnnotate(a, v);
                    }, &positional);
}

int MergeCommand(const std::vector<std::string>& args) {
  po::options_description options("merge options");
  options.add_options()
      ("main", po::value<std::string>()->required(), "the main database (written, in one transaction)")
      ("shards", po::value<std::vector<std::string>>()->multitoken(), "shard databases")
      ("quiet", "print nothing on success");
  po::positional_options_description positional;
  positional.add("main", 1).add("shards", -1);
  return RunCommand("merge", "MAIN.sqlite SHARD.sqlite...", options, args,
                    [](const po::variables_map& v) {
                      const auto shards = v.count("shards") ? v["shards"].as<std::vector<std::string>>()
                                                            : std::vector<std::string>{};
                      const MergeSummary merged = MergeShards(v["main"].as<std::string>(), shards);
                      if (!v.count("quiet")) PrintMerge(shards, merged);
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
