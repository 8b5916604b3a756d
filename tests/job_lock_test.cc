// One job at a time per database, and the edges of SQLite files: two real `annotate` processes
// on one database, a holder killed with SIGKILL, a 0-byte file, merge into nothing, a database
// on a read-only file system, read-only commands that leave no -wal/-shm behind, and the stage
// compare-and-set behind the lock.
#include "annotator/sequence_state.h"
#include "db/database.h"
#include "db/job_lock.h"
#include "farm_fixture.h"
#include "run_command.h"
#include "skip.h"

#include <catch2/catch.hpp>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

using namespace maskfarm;
using namespace maskfarm_test;
namespace fs = std::filesystem;

namespace {

// Waits (at most a minute) for the event: `path` exists.
void AwaitFile(const fs::path& path) {
  for (int i = 0; i < 6000 && !fs::exists(path); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(fs::exists(path));
}

int ExitCodeOf(pid_t pid) {
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A farm whose SLAM (maskfarm slam itself) first says it started, then waits for `release`.
struct GatedFarm {
  fs::path started, release;
  FarmDir dir;
  explicit GatedFarm(const std::string& name)
      : started(fs::temp_directory_path() / "maskfarm_farm_test" / (name + "-started")),
        release(fs::temp_directory_path() / "maskfarm_farm_test" / (name + "-release")),
        dir(name, {"late-mover"},
            R"({"samples": 2, "runs": 1, "k0": 10, "k1": 10, "thresholds": [0.5], "method": "paper",
                "backend": {"type": "command", "command": "touch )" + started.string() +
                R"(; while [ ! -e )" + release.string() + R"( ]; do sleep 0.02; done; exec )" +
                MASKFARM_BINARY + R"( slam --sequence {sequence} --out {output} --seed {seed} --mode rgbd"}})") {
    fs::remove(started);
    fs::remove(release);
  }
};

}  // namespace

TEST_CASE("one job per database: a second annotate is refused naming the first, and a killed holder frees it",
          "[farm][lock]") {
  GatedFarm farm("lock");
  const pid_t first = SpawnMaskfarm(farm.dir.Args(farm.dir.Db()));
  AwaitFile(farm.started);  // event: the first job is running its SLAM
  const CommandResult second = RunMaskfarm(farm.dir.Args(farm.dir.Db()));
  INFO(second.out);
  CHECK(second.exit_code == 1);
  CHECK_THAT(second.out, Catch::Contains(farm.dir.Db() + ": another maskfarm job is using this database"));
  CHECK_THAT(second.out, Catch::Contains("pid " + std::to_string(first) + ", since "));
  CHECK_THAT(second.out, Catch::Contains(", annotate)"));
  // So does a merge into it, and the Slurm planner.
  CHECK_THAT(RunMaskfarm("merge " + farm.dir.Db() + " " + farm.dir.Db()).out,
             Catch::Contains("another maskfarm job is using this database"));
  std::ofstream(farm.release).close();
  REQUIRE(ExitCodeOf(first) == 0);
  const std::string fingerprint = Fingerprint(farm.dir.Db());
  // Free again: a second job now finds everything done and changes nothing.
  const CommandResult again = RunMaskfarm(farm.dir.Args(farm.dir.Db()));
  INFO(again.out);
  REQUIRE(again.exit_code == 0);
  REQUIRE(Fingerprint(farm.dir.Db()) == fingerprint);

  // A holder killed with SIGKILL leaves no stale lock: the next job resumes at once.
  GatedFarm killed("lock-killed");
  const pid_t holder = SpawnMaskfarm(killed.dir.Args(killed.dir.Db()));
  AwaitFile(killed.started);
  ::kill(holder, SIGKILL);
  REQUIRE(ExitCodeOf(holder) == -1);
  std::ofstream(killed.release).close();
  const CommandResult resumed = RunMaskfarm(killed.dir.Args(killed.dir.Db()));
  INFO(resumed.out);
  REQUIRE(resumed.exit_code == 0);
  REQUIRE(Fingerprint(killed.dir.Db()) == fingerprint);
}

TEST_CASE("the stage compare-and-set: a derived write from a stale state records nothing", "[db][lock]") {
  const fs::path path = fs::temp_directory_path() / "maskfarm_farm_test" / "cas.sqlite";
  fs::create_directories(path.parent_path());
  fs::remove(path);
  Database db(path.string());
  SequenceRecord record;
  record.name = "s";
  record.frames = 4;
  record.classes = {"person"};
  record.stamps = {0, 1, 2, 3};
  record.images = {"a", "b", "c", "d"};
  DerivedRecords start;
  start.sequence = record;
  RecordDerived(db, "s", start, std::nullopt, SequenceStage::kSampling);
  // A second start of the same sequence (what a second job would derive) is refused.
  REQUIRE_THROWS_WITH(RecordDerived(db, "s", start, std::nullopt, SequenceStage::kSampling),
                      Catch::Contains("s is at stage sampling, not (none): another job changed it"));
  DerivedRecords label;
  label.label = LabelRecord{"s", "0011", {}, {}, 10.0, ""};  // any label
  REQUIRE_THROWS_WITH(RecordDerived(db, "s", label, SequenceStage::kEvaluating, SequenceStage::kLabelled),
                      Catch::Contains("s is at stage sampling, not evaluating"));
  REQUIRE_FALSE(db.FindLabel("s"));
  REQUIRE(db.FindSequence("s")->stage == SequenceStage::kSampling);
}

TEST_CASE("a 0-byte database is a new one, and merge never creates its main database", "[farm][lock]") {
  const FarmDir dir("empty-db", {"late-mover"}, kSmallConfig);
  std::ofstream(dir.Db()).close();  // what a full disk at creation leaves
  REQUIRE(fs::file_size(dir.Db()) == 0);
  CHECK_THAT(RunMaskfarm("status --db " + dir.Db()).out, Catch::Contains(dir.Db() + ": empty database"));
  const CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE(Database(dir.Db(), Database::Mode::kReadOnly).FindLabel("late-mover"));

  for (const std::string& main : {(dir.root / "missing.sqlite").string(), (dir.root / "zero.sqlite").string()}) {
    if (main.find("zero") != std::string::npos) std::ofstream(main).close();
    const CommandResult merged = RunMaskfarm("merge " + main + " " + dir.Db());
    INFO(merged.out);
    CHECK(merged.exit_code == 1);
    CHECK_THAT(merged.out, Catch::Contains(main + ": no such database (or an empty file)"));
    CHECK((!fs::exists(main) || fs::file_size(main) == 0));
    CHECK_FALSE(fs::exists(main + "-wal"));
  }
  const CommandResult folder = RunMaskfarm(dir.Args(dir.root.string()));
  CHECK(folder.exit_code == 1);
  CHECK_THAT(folder.out, Catch::Contains(dir.root.string() + ": is a folder, not a database file"));
}

TEST_CASE("read-only commands: on a read-only file system they work, and they leave no -wal or -shm behind",
          "[farm][lock]") {
  const FarmDir dir("readonly", {"late-mover"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db())).exit_code == 0);
  const fs::path out = dir.root / "out";
  for (const std::string& command : {"status --db " + dir.Db(), "export --db " + dir.Db() + " --format json --out " +
                                         (out / "labels").string(),
                                     "report --db " + dir.Db() + " --out " + (out / "report").string()}) {
    const CommandResult r = RunMaskfarm(command);
    INFO(command << "\n" << r.out);
    CHECK(r.exit_code == 0);
    CHECK_FALSE(fs::exists(dir.Db() + "-wal"));
    CHECK_FALSE(fs::exists(dir.Db() + "-shm"));
  }
  // The same folder mounted read-only (a bind mount in a mount namespace of its own, gone with it).
  const fs::path mounted = dir.root / "mounted";
  fs::create_directories(mounted);
  const std::string db = (mounted / "labels.sqlite").string();
  const std::string in_namespace = "unshare -m sh -c 'mount --bind " + dir.root.string() + " " + mounted.string() +
                                   " && mount -o remount,ro,bind " + mounted.string() + " && ";
  if (RunCommand(in_namespace + "touch " + db + "'").out.find("Read-only file system") == std::string::npos) {
    MASKFARM_SKIP("cannot make a read-only bind mount here (needs root and mount namespaces)");
    return;
  }
  const std::string stdout_only = (dir.root / "status.txt").string();
  for (const std::string& command :
       {"status --db " + db + " > " + stdout_only, "export --db " + db + " --format csv --out " + (out / "csv").string(),
        "report --db " + db + " --out " + (out / "report-ro").string(),
        "annotate " + (dir.root / "dataset").string() + " --from " + db + " --shard 0/1 --db " +
            (out / "shard.sqlite").string() + " --config " + (dir.root / "farm.json").string() + " --quiet"}) {
    const CommandResult r = RunCommand(in_namespace + "exec " + MASKFARM_BINARY + " " + command + "'");
    INFO(command << "\n" << r.out);
    CHECK(r.exit_code == 0);
  }
  std::ifstream status(stdout_only);
  const std::string text((std::istreambuf_iterator<char>(status)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("late-mover"));
  CHECK(fs::exists(out / "csv"));
  // A job that would write there is refused, naming the file.
  const CommandResult job = RunCommand(in_namespace + "exec " + MASKFARM_BINARY + " " + dir.Args(db) + "'");
  CHECK(job.exit_code == 1);
  CHECK_THAT(job.out, Catch::Contains(db));
}
