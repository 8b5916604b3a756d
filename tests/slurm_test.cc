// `maskfarm slurm --submit` on a real single-node Slurm cluster (slurmctld, slurmd and munge,
// started by scripts/test.sh, which sets MASKFARM_SLURM=1 when the cluster answers).
#include "db/database.h"
#include "farm_fixture.h"
#include "run_command.h"
#include "skip.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

using namespace maskfarm;
using namespace maskfarm_test;
namespace fs = std::filesystem;

namespace {

bool SlurmIsUp() {
  const char* up = std::getenv("MASKFARM_SLURM");
  return up && std::string(up) == "1";
}

// The jobs of the chain of `main` that Slurm still holds (pending or running): those whose
// script lies in its .slurm folder (tests running at the same time have chains of their own).
int QueuedJobs(const std::string& main) {
  FILE* pipe = popen("squeue -h -o %4000o 2>/dev/null", "r");  // wide: paths in full
  REQUIRE(pipe != nullptr);
  int jobs = 0;
  std::string line;
  for (int c; (c = fgetc(pipe)) != EOF;) {
    if (c != '\n') {
      line += static_cast<char>(c);
      continue;
    }
    jobs += line.rfind(main + ".slurm/", 0) == 0;
    line.clear();
  }
  REQUIRE(pclose(pipe) == 0);
  return jobs;
}

std::string Logs(const fs::path& dir) {
  std::string all;
  if (!fs::is_directory(dir)) return all;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    all += "== " + entry.path().filename().string() + "\n" + text.str();
  }
  return all;
}

// Submits the chain of `dir`'s dataset into `main` (2 tasks of 1 CPU, and `options`) and waits
// until Slurm holds none of its jobs, calling `while_queued` meanwhile. The deadline only keeps a
// broken chain from hanging the suite; nothing is judged by time. Returns the chain's logs.
std::string RunChain(const FarmDir& dir, const std::string& main, const std::function<void()>& while_queued,
                     const std::string& options = "") {
  REQUIRE(QueuedJobs(main) == 0);  // no chain of an earlier run of this test still writes here
  const CommandResult submitted =
      RunMaskfarm("slurm " + (dir.root / "dataset").string() + " --db " + main + " --config " +
                  (dir.root / "farm.json").string() + " --tasks 2 --cpus-per-task 1 --scratch " +
                  (dir.root / "scratch").string() + " --submit" + options);
  INFO(submitted.out);
  REQUIRE(submitted.exit_code == 0);
  REQUIRE_THAT(submitted.out, Catch::Contains("cycle 0: step"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(20);
  while (QueuedJobs(main) > 0 && std::chrono::steady_clock::now() < deadline) {
    while_queued();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  REQUIRE(QueuedJobs(main) == 0);
  return Logs(main + ".slurm/logs");
}

// How many steps the chain ran (each writes a log of its own).
int StepLogs(const std::string& main) {
  int steps = 0;
  for (const auto& entry : fs::directory_iterator(main + ".slurm/logs")) {
    steps += entry.path().filename().string().rfind("step-", 0) == 0;
  }
  return steps;
}

}  // namespace

TEST_CASE("slurm: a dataset annotated through maskfarm slurm --submit equals a plain annotate", "[slurm]") {
  if (!SlurmIsUp()) {
    MASKFARM_SKIP("no Slurm cluster (scripts/test.sh starts one as root; MASKFARM_SLURM is not 1)");
    return;
  }
  const FarmDir dir("slurm", {"late-mover", "two-class"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db("plain.sqlite"))).exit_code == 0);
  const std::string main = dir.Db("main.sqlite");
  // The chain ends when the last step finds every sequence labelled and submits nothing;
  // `status` reads MAIN while the chain runs (each step replaces it whole).
  // --cycle-seconds 0: every round goes to shards, a cycle each.
  int status_reads = 0;
  const std::string logs = RunChain(dir, main, [&] {
    if (!fs::exists(main)) return;
    const CommandResult during = RunMaskfarm("status --db " + main);
    INFO(during.out);
    REQUIRE(during.exit_code == 0);
    ++status_reads;
  }, " --cycle-seconds 0");
  INFO(logs);
  REQUIRE(status_reads > 0);
  REQUIRE(StepLogs(main) > 4);
  REQUIRE_THAT(logs, Catch::Contains("is labelled in " + main));
  REQUIRE(Fingerprint(main) == Fingerprint(dir.Db("plain.sqlite")));
  REQUIRE(Database(main, Database::Mode::kReadOnly).IntegrityOk());
  // status reads the main database the chain wrote.
  const CommandResult status = RunMaskfarm("status --db " + main + " --json");
  REQUIRE(status.exit_code == 0);
  REQUIRE_THAT(status.out, Catch::Contains("\"stage\":\"labelled\""));
}

TEST_CASE("slurm: the step does the rounds shorter than a cycle's cost itself", "[slurm]") {
  if (!SlurmIsUp()) {
    MASKFARM_SKIP("no Slurm cluster (scripts/test.sh starts one as root; MASKFARM_SLURM is not 1)");
    return;
  }
  const FarmDir dir("slurm-short-rounds", {"late-mover"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db("plain.sqlite"))).exit_code == 0);
  const std::string main = dir.Db("main.sqlite");
  const std::string logs = RunChain(dir, main, [] {});  // the default cost: 60 s
  INFO(logs);
  REQUIRE_THAT(logs, Catch::Contains("is labelled in " + main));
  // The first step draws the samples; the shards run them; the second step does the rest.
  REQUIRE(StepLogs(main) == 2);
  REQUIRE(Fingerprint(main) == Fingerprint(dir.Db("plain.sqlite")));
}

TEST_CASE("slurm: the scripts are written, and say how to submit them, without --submit", "[slurm]") {
  const FarmDir dir("slurm-scripts", {"late-mover"}, kSmallConfig);
  const std::string main = dir.Db("main db.sqlite");  // a space: every path is one word
  const CommandResult r = RunMaskfarm("slurm " + (dir.root / "dataset").string() + " --db '" + main +
                                      "' --tasks 3 --partition short --time 01:00:00 " +
                                      "--sbatch-arg=--account=lab");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("sbatch --parsable --array=0-2"));
  std::ifstream shard(main + ".slurm/shard.sh");
  std::stringstream text;
  text << shard.rdbuf();
  REQUIRE_THAT(text.str(), Catch::Contains("#SBATCH --partition=short") &&
                               Catch::Contains("#SBATCH --time=01:00:00") &&
                               Catch::Contains("#SBATCH --account=lab") &&
                               Catch::Contains("--shard \"$SLURM_ARRAY_TASK_ID/3\"") &&
                               Catch::Contains("'" + main + "'"));
  // bash reads both scripts.
  REQUIRE(std::system(("bash -n '" + main + ".slurm/shard.sh' && bash -n '" + main + ".slurm/step.sh'").c_str()) == 0);
  const CommandResult bad = RunMaskfarm("slurm " + (dir.root / "dataset").string() + " --db x.sqlite --tasks 0");
  REQUIRE(bad.exit_code != 0);
  REQUIRE_THAT(bad.out, Catch::Contains("--tasks must be >= 1"));
}

TEST_CASE("slurm: a SLAM that crashes on the cluster stops the chain with the sequence's reason", "[slurm]") {
  if (!SlurmIsUp()) {
    MASKFARM_SKIP("no Slurm cluster (scripts/test.sh starts one as root; MASKFARM_SLURM is not 1)");
    return;
  }
  const FarmDir dir("slurm-crash", {"late-mover"},
                    R"({"samples": 2, "runs": 1, "k0": 10, "k1": 10, "retries": 0,
                        "backend": {"type": "command", "command": "kill -SEGV $$"}})");
  const std::string main = dir.Db("main.sqlite");
  const std::string logs = RunChain(dir, main, [] {});
  INFO(logs);
  // The step that advanced the sequence recorded why it failed, and the chain stopped there.
  REQUIRE_THAT(logs, Catch::Contains("late-mover failed: 4 of 4 runs of stage samples did not end ok"));
  const Database db(main, Database::Mode::kReadOnly);
  REQUIRE(db.IntegrityOk());
  REQUIRE(db.FindSequence("late-mover")->stage == SequenceStage::kSampling);
  for (const auto& run : db.Runs("late-mover")) REQUIRE(run.status == RunStatus::kCrashed);
}
