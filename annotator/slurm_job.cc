#include "annotator/slurm_job.h"

#include "annotator/job_input.h"

#include "core/atomic_file.h"
#include "dataset/sequence_reader.h"
#include "db/database.h"
#include "db/job_lock.h"
#include "slam_runner/command_backend.h"

#include <nlohmann/json.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

std::string Words(const std::vector<std::string>& words) {
  std::string line;
  for (const auto& w : words) line += (line.empty() ? "" : " ") + ShellQuote(w);
  return line;
}

// A number as the shortest text that reads back the same.
std::string Number(double value) {
  std::ostringstream text;
  text.precision(17);
  text << value;
  return text.str();
}

// The #SBATCH lines every job of the chain shares (the log path is given at submission: #SBATCH
// lines cannot quote).
std::string SbatchHeader(const SlurmOptions& o, const std::string& name) {
  std::string h = "#SBATCH --job-name=" + name + "\n";
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) h += "#SBATCH --time=" + o.time + "\n";
  for (const auto& a : o.sbatch_args) h += "#SBATCH " + a + "\n";
  return h;
}

// The words of `maskfarm annotate` shared by the shards and the step.
std::vector<std::string> AnnotateWords(const SlurmOptions& o) {
  std::vector<std::string> w = {o.maskfarm, "annotate", o.dataset};
  if (!o.config.empty()) w.insert(w.end(), {"--config", o.config});
  w.insert(w.end(), {"--cache", (fs::path(SlurmDir(o.database)) / "cache").string()});
  if (!o.sequences.empty()) {
    std::string names;
    for (const std::string& name : o.sequences) names += (names.empty() ? "" : ",") + name;
    w.insert(w.end(), {"--sequences", names});
  }
  return w;
}

// The words of this very command, for the next cycle (the step calls it).
std::vector<std::string> SlurmWords(const SlurmOptions& o) {
  std::vector<std::string> w = {o.maskfarm, "slurm", o.dataset, "--db", o.database};
  if (!o.config.empty()) w.insert(w.end(), {"--config", o.config});
  w.insert(w.end(), {"--tasks", std::to_string(o.tasks), "--cpus-per-task",
                     std::to_string(o.cpus_per_task), "--scratch", o.scratch, "--cycle-seconds",
                     Number(o.cycle_seconds), "--max-cycles",
                     std::to_string(o.max_cycles), "--submit"});
  if (!o.partition.empty()) w.insert(w.end(), {"--partition", o.partition});
  if (!o.time.empty()) w.insert(w.end(), {"--time", o.time});
  for (const auto& a : o.sbatch_args) w.push_back("--sbatch-arg=" + a);
  return w;
}

// What both scripts start with: what they are (`about`, comment lines), their #SBATCH lines, strict
// bash, the cycle argument, and a scratch folder of their own that goes when they end.
std::string ScriptHead(const SlurmOptions& o, const std::string& name, const std::string& about,
                       const std::string& scratch_name, const std::string& more_sbatch = "") {
  return "#!/usr/bin/env bash\n" + about + "# Written by `maskfarm slurm`; argument: the cycle.\n" +
         SbatchHeader(o, name) + "#SBATCH --cpus-per-task=" + std::to_string(o.cpus_per_task) + "\n" +
         more_sbatch + "set -euo pipefail\nshopt -s nullglob\ncycle=$1\n"
         "scratch=\"" + o.scratch + "/" + scratch_name + "\"\n"
         "mkdir -p \"$scratch\"\ntrap 'rm -rf \"$scratch\"' EXIT\n";
}

std::string ShardScript(const SlurmOptions& o) {
  const fs::path dir = SlurmDir(o.database);
  std::vector<std::string> annotate = AnnotateWords(o);
  annotate.insert(annotate.end(), {"--from", o.database});
  return ScriptHead(o, "maskfarm-shard",
                    "# maskfarm: one shard of a cycle (array task I of N does shard I/N), on node-local\n"
                    "# scratch; the finished shard database is moved into shards/ whole.\n",
                    "maskfarm-$SLURM_JOB_ID-$SLURM_ARRAY_TASK_ID", "#SBATCH --requeue\n") +
         Words(annotate) + " --shard \"$SLURM_ARRAY_TASK_ID/" + std::to_string(o.tasks) +
         "\" --db \"$scratch/shard.sqlite\" --jobs \"${SLURM_CPUS_PER_TASK:-1}\" --quiet\n"
         "out=" + ShellQuote((dir / "shards").string()) + "/$cycle-$SLURM_ARRAY_TASK_ID.sqlite\n"
         "cp \"$scratch/shard.sqlite\" \"$out.partial-$SLURM_JOB_ID\"\n"
         "mv -f \"$out.partial-$SLURM_JOB_ID\" \"$out\"\n";
}

std::string StepScript(const SlurmOptions& o) {
  const fs::path dir = SlurmDir(o.database);
  std::vector<std::string> advance = AnnotateWords(o);
  advance.insert(advance.end(), {"--db", "$work", "--no-runs", "--step-seconds", Number(o.cycle_seconds),
                                 "--jobs", "$jobs", "--quiet"});
  const std::string main = ShellQuote(o.database);
  return ScriptHead(o, "maskfarm-step",
                    "# maskfarm: the step after a cycle's shards: merge them into a copy of the main\n"
                    "# database on scratch and advance the stages (one process), put the copy back\n"
                    "# whole (a rename), start the next cycle. It holds the main database's job\n"
                    "# lock (db/job_lock.h) from the copy to the rename.\n",
                    "maskfarm-step-$SLURM_JOB_ID") +
         "lock=" + ShellQuote(JobLock::LockPath(o.database)) + "\n"
         "exec 9>>\"$lock\"\n"
         "flock -n 9 || { echo \"maskfarm-step: \"" + main + "\": another maskfarm job is using this database ($(cat \"$lock\"))\" >&2; exit 1; }\n"
         "printf 'host %s, pid %s, since %s, slurm step\\n' \"$(hostname)\" \"$$\" \"$(date -u +%Y-%m-%dT%H:%M:%SZ)\" > \"$lock\"\n"
         "work=\"$scratch/main.sqlite\"\njobs=\"${SLURM_CPUS_PER_TASK:-1}\"\n"
         "if [ -f " + main + " ]; then cp " + main + " \"$work\"; fi\n"
         "shards=(" + ShellQuote((dir / "shards").string()) + "/\"$cycle\"-*.sqlite)\n" +
         "merge=()\nfor s in \"${shards[@]}\"; do merge+=(--merge \"$s\"); done\n" +
         // $work must stay a variable: replace the quoted placeholder word.
         [&] {
           std::string line = Words(advance);
           for (const std::string variable : {"$work", "$jobs"}) {
             const std::string quoted = ShellQuote(variable);
             line.replace(line.find(quoted), quoted.size(), "\"" + variable + "\"");
           }
           return line;
         }() + " \"${merge[@]}\" || status=$?\n" +
         "if [ -f \"$work\" ]; then\n"
         "  cp \"$work\" " + main + ".partial-$SLURM_JOB_ID\n"
         "  mv -f " + main + ".partial-$SLURM_JOB_ID " + main + "\n"
         "fi\n"
         "exec 9>&-  # the lock: the next cycle's planner takes it\n"
         "[ \"${status:-0}\" = 0 ] || exit \"$status\"  # the shards stay, for a look\n"
         "rm -f \"${shards[@]}\"\n" +
         Words(SlurmWords(o)) + " --cycle $((cycle + 1))\n";
}

struct Captured {
  int exit_code = -1;
  std::string out;
};

// Runs `argv` (searched in PATH) and returns its exit code and stdout.
Captured RunCapturing(const std::vector<std::string>& argv) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::runtime_error("cannot create a pipe");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  Captured c;
  char buffer[4096];
  for (ssize_t n; spawned == 0 && (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) {
    c.out.append(buffer, static_cast<size_t>(n));
  }
  ::close(pipe_fds[0]);
  if (spawned != 0) throw std::runtime_error(argv[0] + ": cannot run (is Slurm installed?)");
  int status = 0;
  ::waitpid(pid, &status, 0);
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return c;
}

// Submits `words` with sbatch --parsable; returns the job id.
std::string Submit(std::vector<std::string> words) {
  words.insert(words.begin(), {"sbatch", "--parsable"});
  const Captured c = RunCapturing(words);
  const std::string id = c.out.substr(0, c.out.find_first_of(";\n"));
  if (c.exit_code != 0 || id.empty()) {
    throw std::runtime_error("sbatch refused " + words.at(words.size() - 2) + " (exit " +
                             std::to_string(c.exit_code) + ")");
  }
  return id;
}

// Where the chain stands: whether it is done, and a signature that changes with any progress.
struct ChainState {
  bool exists = false;
  bool labelled = false;
  std::string signature;
};

ChainState ReadChainState(const SlurmOptions& o) {
  ChainState state;
  if (!fs::exists(o.database)) return state;
  state.exists = true;
  // Opened for writing, though only read: closing the last connection folds any WAL into the
  // file, which the step copies and the shards read as a snapshot. So it waits for no job: one
  // that holds the database is refused here.
  const JobLock lock(o.database, "slurm");
  const Database db(o.database);
  long runs = 0;
  std::string stages;
  std::set<std::string> labelled;
  for (const SequenceRecord& s : db.Sequences()) {
    // The chain stops at a failed sequence; a new chain (cycle 0) tries it again, as a new
    // annotate does.
    if (!s.failure.empty() && o.cycle > 0) {
      throw std::runtime_error(o.database + ": sequence " + s.name + " failed: " + s.failure);
    }
    runs += static_cast<long>(db.RunKeys(s.name).size());
    stages += s.name + "=" + SequenceStageName(s.stage) + ";";
    if (s.stage == SequenceStage::kLabelled) labelled.insert(s.name);
  }
  state.labelled = true;
  for (const std::string& name : o.sequences) state.labelled &= labelled.count(name) > 0;
  state.signature = std::to_string(runs) + "|" + stages;
  return state;
}

// Counts the cycles in a row that recorded nothing new (cycles.json beside the scripts).
int CountStalls(const SlurmOptions& o, const ChainState& state) {
  const fs::path file = fs::path(SlurmDir(o.database)) / "cycles.json";
  nlohmann::json last = nlohmann::json::object();
  if (o.cycle > 0 && fs::exists(file)) {
    std::ifstream in(file);
    last = nlohmann::json::parse(in, nullptr, false);
  }
  int stalls = 0;
  if (last.is_object() && last.value("signature", "") == state.signature) {
    stalls = last.value("stalls", 0) + 1;
  }
  WriteFileAtomically(file.string(),
                      nlohmann::json{{"cycle", o.cycle}, {"signature", state.signature}, {"stalls", stalls}}
                          .dump() + "\n");
  return stalls;
}

}  // namespace

void SlurmOptions::Check() const {
  if (tasks < 1) throw std::invalid_argument("--tasks must be >= 1");
  if (cpus_per_task < 1) throw std::invalid_argument("--cpus-per-task must be >= 1");
  if (!(cycle_seconds >= 0)) throw std::invalid_argument("--cycle-seconds must be >= 0");
  if (cycle < 0 || max_cycles < 0) throw std::invalid_argument("--cycle and --max-cycles must be >= 0");
  for (const auto& a : sbatch_args) {
    if (a.rfind("-", 0) != 0 || a.find('\n') != std::string::npos) {
      throw std::invalid_argument("--sbatch-arg '" + a + "': expected one sbatch option, like --account=lab");
    }
  }
}

std::string SlurmDir(const std::string& database) {
  return fs::absolute(database).lexically_normal().string() + ".slurm";
}

std::vector<std::string> WriteSlurmScripts(const SlurmOptions& options) {
  const fs::path dir = SlurmDir(options.database);
  for (const char* sub : {"logs", "shards", "cache"}) fs::create_directories(dir / sub);
  const std::string shard = (dir / "shard.sh").string(), step = (dir / "step.sh").string();
  WriteFileAtomically(shard, ShardScript(options));
  WriteFileAtomically(step, StepScript(options));
  return {shard, step};
}

// The options with the sequences to annotate: those maskfarm check finds usable. The others are
// reported at every cycle (in the step's log) and never planned.
SlurmOptions WithUsableSequences(SlurmOptions o, std::vector<std::string>& skipped) {
  const ChosenSequences chosen = ChooseSequences(o.dataset, {}, {}, CheckOptions{});
  for (const SequenceCheck& check : chosen.refused) {
    std::cerr << "slurm: skipped " << Verdict(check) << "\n";
    skipped.push_back(check.name);
  }
  if (chosen.usable.empty()) throw std::runtime_error(o.dataset + ": no usable sequence (maskfarm check says why)");
  o.sequences.clear();
  for (const Sequence& s : chosen.usable) o.sequences.push_back(s.name);
  return o;
}

void RunSlurmCycle(const SlurmOptions& checked_options) {
  checked_options.Check();
  std::vector<std::string> skipped;
  const SlurmOptions options = WithUsableSequences(checked_options, skipped);
  const std::vector<std::string> scripts = WriteSlurmScripts(options);
  const ChainState state = ReadChainState(options);
  if (state.labelled && !skipped.empty()) {  // the chain ends, but not with every sequence
    throw std::runtime_error(options.database + ": every usable sequence is labelled; " + std::to_string(skipped.size()) +
                             " skipped as unusable (" + skipped.front() + (skipped.size() > 1 ? ", ..." : "") +
                             "; maskfarm check says why)");
  }
  if (state.labelled) {
    std::cout << "slurm: every sequence of " << options.dataset << " is labelled in " << options.database << "\n";
    return;
  }
  if (options.cycle > options.max_cycles) {
    throw std::runtime_error(options.database + ": " + std::to_string(options.max_cycles) +
                             " cycles done and still not labelled (--max-cycles)");
  }
  if (CountStalls(options, state) >= options.max_stalls) {
    throw std::runtime_error(options.database + ": " + std::to_string(options.max_stalls) +
                             " cycles in a row recorded nothing new; see the logs in " +
                             SlurmDir(options.database) + "/logs");
  }
  const std::string cycle = std::to_string(options.cycle);
  const fs::path logs = fs::path(SlurmDir(options.database)) / "logs";
  const std::string step_log = "--output=" + (logs / "step-%j.out").string();
  const std::string shard_log = "--output=" + (logs / "shard-%A-%a.out").string();
  if (!options.submit) {
    std::cout << "slurm: wrote " << scripts[0] << " and " << scripts[1] << "; run the cycle with:\n"
              << "  id=$(sbatch --parsable --array=0-" << options.tasks - 1 << " " << ShellQuote(shard_log)
              << " " << ShellQuote(scripts[0]) << " " << cycle << ")\n"
              << "  sbatch --dependency=afterany:$id " << ShellQuote(step_log) << " "
              << ShellQuote(scripts[1]) << " " << cycle << "\n";
    return;
  }
  if (!state.exists) {  // the first step creates the database and draws the samples
    std::cout << "slurm: cycle " << cycle << ": step " << Submit({step_log, scripts[1], cycle}) << "\n";
    return;
  }
  const std::string array =
      Submit({"--array=0-" + std::to_string(options.tasks - 1), shard_log, scripts[0], cycle});
  const std::string step = Submit({"--dependency=afterany:" + array, step_log, scripts[1], cycle});
  std::cout << "slurm: cycle " << cycle << ": shards " << array << " (" << options.tasks
            << " tasks), then step " << step << "\n";
}

}  // namespace maskfarm
