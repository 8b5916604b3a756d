#include "annotator/slurm_job.h"
#include "cli/command_line.h"

#include <filesystem>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

std::string Absolute(const std::string& path) {
  return std::filesystem::absolute(path).lexically_normal().string();
}

}  // namespace

int SlurmCommand(const std::vector<std::string>& args) {
  const SlurmOptions defaults;
  po::options_description options("slurm options");
  options.add_options()
      ("dataset", po::value<std::string>()->required(), "dataset folder")
      ("db", po::value<std::string>()->required(), "the main database (on a file system every node sees)")
      ("config", po::value<std::string>(), "farm config JSON")
      ("tasks", po::value<int>()->default_value(defaults.tasks), "array tasks (shards) per cycle")
      ("cpus-per-task", po::value<int>()->default_value(defaults.cpus_per_task), "CPUs, and SLAM workers, per task")
      ("partition", po::value<std::string>(), "sbatch --partition")
      ("time", po::value<std::string>(), "sbatch --time, per task")
      ("sbatch-arg", po::value<std::vector<std::string>>(), "one more sbatch option (repeatable), given as --sbatch-arg=--account=lab")
      ("scratch", po::value<std::string>()->default_value(defaults.scratch), "node-local scratch (shell words, evaluated on the node)")
      ("cycle-seconds", po::value<double>()->default_value(defaults.cycle_seconds),
       "what a cycle of shards costs beyond its runs (queueing, start-up): rounds the step can do in less, it does itself (0: none)")
      ("max-cycles", po::value<int>()->default_value(defaults.max_cycles), "give up after this many cycles")
      ("cycle", po::value<int>()->default_value(0), "(used by the step) the cycle to start")
      ("submit", "submit the next cycle (without it, only write the scripts and say how)");
  po::positional_options_description positional;
  positional.add("dataset", 1);
  return RunCommand("slurm", "DATASET --db MAIN.sqlite [--config FARM.json] [--tasks N] [--submit]",
                    options, args, [](const po::variables_map& v) {
                      SlurmOptions s;
                      s.dataset = Absolute(v["dataset"].as<std::string>());
                      s.database = Absolute(v["db"].as<std::string>());
                      if (v.count("config")) s.config = Absolute(v["config"].as<std::string>());
                      s.maskfarm = std::filesystem::read_symlink("/proc/self/exe").string();
                      s.tasks = v["tasks"].as<int>();
                      s.cpus_per_task = v["cpus-per-task"].as<int>();
                      if (v.count("partition")) s.partition = v["partition"].as<std::string>();
                      if (v.count("time")) s.time = v["time"].as<std::string>();
                      if (v.count("sbatch-arg")) s.sbatch_args = v["sbatch-arg"].as<std::vector<std::string>>();
                      s.scratch = v["scratch"].as<std::string>();
                      s.cycle_seconds = v["cycle-seconds"].as<double>();
                      s.max_cycles = v["max-cycles"].as<int>();
                      s.cycle = v["cycle"].as<int>();
                      s.submit = v.count("submit") > 0;
                      RunSlurmCycle(s);
                      return kExitOk;
                    }, &positional);
}

}  // namespace maskfarm
