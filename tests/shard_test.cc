// One annotation split into shards: `annotate --shard`, `merge`, `annotate --no-runs`, run as a
// user (or a scheduler) runs them, with real processes and SQLite files; and --jobs 0.
#include "core/usable_cpus.h"
#include "db/database.h"
#include "farm_fixture.h"
#include "run_command.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sched.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <string>

using namespace maskfarm;
using namespace maskfarm_test;
namespace fs = std::filesystem;

namespace {

struct ShardedJob {
  const FarmDir& dir;
  std::string main;
  std::string step_options = "";  // more options of the step (annotate --no-runs)

  std::string ShardArgs(int index, int count, const std::string& shard) const {
    return "annotate " + (dir.root / "dataset").string() + " --config " + (dir.root / "farm.json").string() +
           " --from " + main + " --shard " + std::to_string(index) + "/" + std::to_string(count) +
           " --db " + shard + " --jobs 1 --quiet";
  }
  std::string Shard(int cycle, int index) const {
    return (dir.root / ("shard-" + std::to_string(cycle) + "-" + std::to_string(index) + ".sqlite")).string();
  }
  void Advance() const {
    const CommandResult r = RunMaskfarm(dir.Args(main) + " --no-runs" + step_options);
    INFO(r.out);
    REQUIRE(r.exit_code == 0);
  }
  bool Labelled() const {
    for (const auto& s : Database(main, Database::Mode::kReadOnly).Sequences()) {
      if (s.stage != SequenceStage::kLabelled) return false;
    }
    return true;
  }
  // One cycle: every shard, one after another, then the merge and the step.
  void Cycle(int cycle, int count) const {
    std::string shards;
    for (int i = 0; i < count; ++i) {
      const CommandResult r = RunMaskfarm(ShardArgs(i, count, Shard(cycle, i)));
      INFO(r.out);
      REQUIRE(r.exit_code == 0);
      shards += " " + Shard(cycle, i);
    }
    const CommandResult merged = RunMaskfarm("merge " + main + shards + " --quiet");
    INFO(merged.out);
    REQUIRE(merged.exit_code == 0);
    Advance();
  }
};

}  // namespace

TEST_CASE("shards: an annotation done in shards and merged equals the plain one", "[shard]") {
  const FarmDir dir("shards", {"late-mover", "two-class"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db("plain.sqlite"))).exit_code == 0);
  const ShardedJob job{dir, dir.Db("main.sqlite")};
  job.Advance();  // creates the database and draws the samples; runs nothing
  REQUIRE(Database(job.main, Database::Mode::kReadOnly).Runs("late-mover").empty());
  int cycles = 0;
  while (!job.Labelled()) {
    REQUIRE(cycles < 40);
    job.Cycle(cycles++, 3);
  }
  REQUIRE(Fingerprint(job.main) == Fingerprint(dir.Db("plain.sqlite")));
  REQUIRE(Database(job.main, Database::Mode::kReadOnly).IntegrityOk());
}

TEST_CASE("shards: a step given --step-seconds does the short rounds itself, with the same result", "[shard]") {
  const FarmDir dir("shards-step", {"late-mover"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db("plain.sqlite"))).exit_code == 0);
  // Long enough for every round after the samples (a few dozen runs of a fraction of a second).
  const ShardedJob job{dir, dir.Db("main.sqlite"), " --step-seconds 1000"};
  job.Advance();  // no run recorded yet to tell how long a round takes: the samples wait for shards
  REQUIRE(Database(job.main, Database::Mode::kReadOnly).Runs("late-mover").empty());
  job.Cycle(0, 2);
  REQUIRE(job.Labelled());
  REQUIRE(Fingerprint(job.main) == Fingerprint(dir.Db("plain.sqlite")));
  const CommandResult wrong = RunMaskfarm(dir.Args(dir.Db("other.sqlite")) + " --step-seconds 5");
  REQUIRE(wrong.exit_code == 2);  // a usage error
  REQUIRE_THAT(wrong.out, Catch::Contains("--step-seconds goes with --no-runs"));
}

TEST_CASE("shards: killed mid-way and run again, merged twice, or from another config", "[shard]") {
  const FarmDir dir("shard-faults", {"late-mover"}, kSmallConfig);
  const ShardedJob job{dir, dir.Db("main.sqlite")};
  job.Advance();
  const std::string shard = job.Shard(0, 0);
  // Killed after its 3rd run: the runs it committed stay, and run again it does only the rest.
  const CommandResult killed = RunMaskfarmWith("MASKFARM_TEST_KILL_AFTER_RUNS=3", job.ShardArgs(0, 2, shard));
  REQUIRE(killed.signal == SIGKILL);
  REQUIRE(Database(shard, Database::Mode::kReadOnly).IntegrityOk());
  const std::vector<RunRecord> before = Database(shard, Database::Mode::kReadOnly).Runs("late-mover");
  REQUIRE(before.size() == 3);
  REQUIRE(RunMaskfarm(job.ShardArgs(0, 2, shard)).exit_code == 0);
  const std::vector<RunRecord> after = Database(shard, Database::Mode::kReadOnly).Runs("late-mover");
  REQUIRE(after.size() == 10);  // half of 8 samples + 2 baselines, 2 runs each
  for (const RunRecord& r : before) {
    bool kept = false;  // the same row, with the duration it was first stored with
    for (const RunRecord& a : after) kept |= a.item == r.item && a.repetition == r.repetition && a.seconds == r.seconds;
    REQUIRE(kept);
  }

  REQUIRE(RunMaskfarm("merge " + job.main + " " + shard + " --quiet").exit_code == 0);
  const auto merged_once = Counts(job.main);
  const std::string fingerprint_once = Fingerprint(job.main);
  const CommandResult again = RunMaskfarm("merge " + job.main + " " + shard);
  REQUIRE(again.exit_code == 0);
  REQUIRE_THAT(again.out, Catch::Contains("0 runs added, 10 already held"));
  REQUIRE(Counts(job.main) == merged_once);
  REQUIRE(Fingerprint(job.main) == fingerprint_once);
  REQUIRE(Database(job.main, Database::Mode::kReadOnly).IntegrityOk());

  // A shard made with another config (another seed: other masks, other runs) is refused whole.
  const FarmDir other("shard-other-config", {"late-mover"},
                      R"({"samples": 8, "runs": 2, "k0": 10, "k1": 10, "seed": 4})");
  const ShardedJob other_job{other, other.Db("main.sqlite")};
  other_job.Advance();
  const std::string foreign = other_job.Shard(0, 1);
  REQUIRE(RunMaskfarm(other_job.ShardArgs(1, 2, foreign)).exit_code == 0);
  const CommandResult refused = RunMaskfarm("merge " + job.main + " " + job.Shard(0, 0) + " " + foreign);
  REQUIRE(refused.exit_code == 1);
  REQUIRE_THAT(refused.out, Catch::Contains(foreign + ": sequence late-mover was annotated with another config"));
  REQUIRE(Counts(job.main) == merged_once);
  REQUIRE(Database(job.main, Database::Mode::kReadOnly).IntegrityOk());

  // A shard whose run differs from the main database's (as if made by another SLAM build).
  {
    Database tampered(shard);
    RunRecord r = tampered.Runs("late-mover").front();
    r.score += 0.25;
    tampered.PutRun(r);
  }
  const CommandResult conflict = RunMaskfarm("merge " + job.main + " " + shard);
  REQUIRE(conflict.exit_code == 1);
  REQUIRE_THAT(conflict.out, Catch::Contains(shard + ": late-mover") && Catch::Contains("differs from the run in"));
  REQUIRE(Counts(job.main) == merged_once);
  REQUIRE(Fingerprint(job.main) == fingerprint_once);
}

TEST_CASE("shards: bad shard specs and a missing main database are one-line errors", "[shard]") {
  const FarmDir dir("shard-bad", {"late-mover"}, kSmallConfig);
  const ShardedJob job{dir, dir.Db("main.sqlite")};
  for (const char* spec : {"2/2", "-1/2", "1", "0/0", "1/2x"}) {
    const CommandResult r = RunMaskfarm("annotate " + (dir.root / "dataset").string() + " --from " + job.main +
                                        " --shard " + spec + " --db " + job.Shard(0, 0));
    INFO(spec << ": " << r.out);
    REQUIRE(r.exit_code != 0);
    REQUIRE_THAT(r.out, Catch::Contains("--shard"));
  }
  const CommandResult missing = RunMaskfarm(job.ShardArgs(0, 2, job.Shard(0, 0)));
  REQUIRE(missing.exit_code == 1);
  REQUIRE_THAT(missing.out, Catch::Contains(job.main + ": no such database"));
  REQUIRE(!fs::exists(job.Shard(0, 0)));
}

TEST_CASE("jobs 0 means the CPUs this process may use: affinity and cgroup quota", "[shard]") {
  REQUIRE(UsableCpus(8, "", "", "") == 8);
  REQUIRE(UsableCpus(8, "max 100000\n", "", "") == 8);
  REQUIRE(UsableCpus(8, "200000 100000\n", "", "") == 2);
  REQUIRE(UsableCpus(8, "150000 100000\n", "", "") == 2);  // 1.5 CPUs of time: two workers
  REQUIRE(UsableCpus(8, "50000 100000\n", "", "") == 1);
  REQUIRE(UsableCpus(2, "400000 100000\n", "", "") == 2);
  REQUIRE(UsableCpus(8, "", "300000\n", "100000\n") == 3);
  REQUIRE(UsableCpus(8, "", "-1\n", "100000\n") == 8);
  REQUIRE(UsableCpus(0, "", "", "") == 1);
  // This process, pinned to one CPU.
  cpu_set_t saved, one;
  REQUIRE(sched_getaffinity(0, sizeof saved, &saved) == 0);
  CPU_ZERO(&one);
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &saved)) {
      CPU_SET(c, &one);
      break;
    }
  }
  REQUIRE(sched_setaffinity(0, sizeof one, &one) == 0);
  const int pinned = UsableCpus();
  REQUIRE(sched_setaffinity(0, sizeof saved, &saved) == 0);
  REQUIRE(pinned == 1);
}

TEST_CASE("shards: made where the data is mounted elsewhere they merge, and export re-points the root", "[shard]") {
  const FarmDir dir("shard-mounts", {"late-mover"}, kSmallConfig);
  const ShardedJob job{dir, dir.Db("main.sqlite")};
  job.Advance();
  // Another node sees the dataset under another path.
  const fs::path elsewhere = dir.root / "mnt" / "data";
  fs::create_directories(elsewhere.parent_path());
  fs::create_directory_symlink(dir.root / "dataset", elsewhere);
  const std::string shard = job.Shard(0, 0);
  std::string args = job.ShardArgs(0, 1, shard);
  args.replace(args.find((dir.root / "dataset").string()), (dir.root / "dataset").string().size(), elsewhere.string());
  REQUIRE(RunMaskfarm(args).exit_code == 0);
  REQUIRE(RunMaskfarm("merge " + job.main + " " + shard + " --quiet").exit_code == 0);
  const SequenceRecord record = *Database(job.main, Database::Mode::kReadOnly).FindSequence("late-mover");
  REQUIRE(record.root == "late-mover");  // relative to the dataset folder
  REQUIRE(fs::path(record.images.at(0)).is_relative());
  for (int cycle = 1; !job.Labelled(); ++cycle) {
    REQUIRE(cycle < 40);
    job.Cycle(cycle, 1);
  }
  // The dataset moves; export finds the images where it is told they are now.
  const fs::path moved = dir.root / "moved";
  fs::rename(dir.root / "dataset", moved);
  const CommandResult exported = RunMaskfarm("export --db " + job.main + " --out " + (dir.root / "labels").string() +
                                             " --format json --dataset-root " + moved.string());
  INFO(exported.out);
  REQUIRE(exported.exit_code == 0);
  std::ifstream in(dir.root / "labels" / "late-mover.json");
  const auto json = nlohmann::json::parse(in);
  REQUIRE(json.at("root").get<std::string>() == (moved / "late-mover").string());
  for (const auto& image : json.at("images")) REQUIRE(fs::exists(image.get<std::string>()));
}
