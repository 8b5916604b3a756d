// The edges of a job as an adversarial user meets them, with real processes and files: a SLAM
// that leaves a setsid daemon, paths that break CSV, a shard planned without --config, status
// while refining, a job interrupted by a signal, a sequence name longer than a file name allows.
#include "core/usable_cpus.h"
#include "db/database.h"
#include "farm_fixture.h"
#include "run_command.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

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

const std::string kSlam = std::string(MASKFARM_BINARY) +
                          " slam --sequence {sequence} --out {output} --seed {seed} --mode rgbd";

bool Alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  return line.substr(line.rfind(')') + 2, 1) != "Z";
}

// A CSV file's rows as RFC 4180 reads them: quoted fields may hold commas, quotes and newlines.
std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::vector<std::string>> rows(1, std::vector<std::string>(1));
  bool quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted && c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
      rows.back().back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (!quoted && c == ',') {
      rows.back().emplace_back();
    } else if (!quoted && c == '\n') {
      rows.emplace_back(1);
    } else {
      rows.back().back() += c;
    }
  }
  if (rows.back().size() == 1 && rows.back()[0].empty()) rows.pop_back();
  return rows;
}

}  // namespace

TEST_CASE("a SLAM's setsid daemons do not outlive its run", "[farm][command]") {
  const fs::path pids = fs::temp_directory_path() / "maskfarm_farm_test" / "daemon-pids";
  fs::create_directories(pids.parent_path());
  fs::remove(pids);
  // Each run starts a daemon in a session of its own (out of the run's process group), waits for
  // it to say its pid (the event), then runs the SLAM and ends.
  const std::string command = "setsid sh -c 'echo $$ > \\\"$MASKFARM_WORKDIR/daemon\\\"; echo $$ >> " +
                              pids.string() + "; exec sleep 300' & while [ ! -s \\\"$MASKFARM_WORKDIR/daemon\\\" ]; "
                              "do sleep 0.01; done; exec " + kSlam;
  const FarmDir dir("daemons", {"late-mover"},
                    R"({"samples": 2, "runs": 1, "k0": 10, "k1": 10, "thresholds": [0.5], "method": "paper",
                        "backend": {"type": "command", "command": ")" + command + R"("}})");
  const CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  std::ifstream in(pids);
  std::vector<pid_t> daemons;
  for (long pid; in >> pid;) daemons.push_back(static_cast<pid_t>(pid));
  REQUIRE(daemons.size() >= 6);  // every run started one
  int alive = 0;
  for (pid_t pid : daemons) {
    if (Alive(pid)) {
      ++alive;
      ::kill(pid, SIGKILL);  // leave nothing behind, even when failing
    }
  }
  REQUIRE(alive == 0);
}

TEST_CASE("CSV export: paths with commas, quotes and newlines stay one field (RFC 4180)", "[farm]") {
  const FarmDir dir("csv", {}, kSmallConfig);
  const fs::path sequence = dir.root / "dataset" / "odd, \"quoted\"\nname";
  fs::copy(SmallSequence("late-mover"), sequence, fs::copy_options::recursive);
  const CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  const fs::path out = dir.root / "csv-out";
  REQUIRE(RunMaskfarm("export --db " + dir.Db() + " --format csv --out " + out.string()).exit_code == 0);
  fs::path csv;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 4 && name.substr(name.size() - 4) == ".csv" && name.find(".scores.") == std::string::npos) {
      csv = entry.path();
    }
  }
  REQUIRE_FALSE(csv.empty());
  const auto rows = ReadCsv(csv.string());
  REQUIRE(rows.size() == 91);  // the header and 90 frames
  for (const auto& row : rows) REQUIRE(row.size() == rows[0].size());
  REQUIRE(rows[0][1] == "list_line");
  REQUIRE(rows[1][1] == "4");  // after the three comment lines of rgb.txt
  REQUIRE_THAT(rows[1][3], Catch::StartsWith(sequence.string() + "/"));
}

TEST_CASE("a shard planned without --config takes the main database's config", "[shard]") {
  const FarmDir dir("shard-config", {"late-mover"}, kSmallConfig);
  const CommandResult planned = RunMaskfarm(dir.Args(dir.Db()) + " --no-runs");
  INFO(planned.out);
  REQUIRE(planned.exit_code == 0);
  const std::string shard = (dir.root / "shard.sqlite").string();
  const CommandResult r = RunMaskfarm("annotate " + (dir.root / "dataset").string() + " --from " + dir.Db() +
                                      " --shard 0/1 --db " + shard + " --jobs 1 --quiet");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE(Database(shard, Database::Mode::kReadOnly).Runs("late-mover").size() == 8 * 2 + 2 * 2);
}

TEST_CASE("status never shows more runs done than in all while refining, and --jobs beyond the CPUs is said",
          "[farm]") {
  const FarmDir dir("status-total", {"late-mover"}, kSmallConfig);
  const int jobs = UsableCpus() + 1;
  const CommandResult r = RunMaskfarm("annotate " + (dir.root / "dataset").string() + " --db " + dir.Db() +
                                      " --config " + (dir.root / "farm.json").string() + " --jobs " +
                                      std::to_string(jobs));
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE_THAT(r.out, Catch::Contains("annotate: --jobs " + std::to_string(jobs) + " on " +
                                      std::to_string(UsableCpus()) + " usable CPU(s)"));
  // The database as it was while refining: every run so far counted in the total.
  const std::string refining = (dir.root / "refining.sqlite").string();
  fs::copy_file(dir.Db(), refining, fs::copy_options::overwrite_existing);
  long refinement = 0;
  {
    Database db(refining);
    for (const RunRecord& run : db.Runs("late-mover")) refinement += run.kind == RunKind::kRefinement;
    db.SetStage("late-mover", SequenceStage::kRefining);
  }
  REQUIRE(refinement > 0);
  const CommandResult status = RunMaskfarm("status --db " + refining + " --json");
  INFO(status.out);
  REQUIRE(status.exit_code == 0);
  const auto s = nlohmann::json::parse(status.out)["sequences"][0];
  REQUIRE(s["stage"] == "refining");
  REQUIRE(s["runs_done"].get<long>() <= s["runs_total"].get<long>());
}

TEST_CASE("a job stopped by a signal says so and how to resume", "[farm][command]") {
  const fs::path started = fs::temp_directory_path() / "maskfarm_farm_test" / "interrupt-started";
  fs::create_directories(started.parent_path());
  fs::remove(started);
  const FarmDir dir("interrupt", {"late-mover"},
                    R"({"samples": 2, "runs": 1, "k0": 10, "k1": 10,
                        "backend": {"type": "command", "command": "touch )" + started.string() + R"(; sleep 300"}})");
  const std::string log = (dir.root / "stderr.txt").string();
  const std::string shell = "exec " + std::string(MASKFARM_BINARY) + " " + dir.Args(dir.Db()) + " 2> " + log;
  pid_t pid = 0;
  const char* argv[] = {"sh", "-c", shell.c_str(), nullptr};
  REQUIRE(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) == 0);
  for (int i = 0; i < 6000 && !fs::exists(started); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(fs::exists(started));  // event: the job is running a SLAM
  ::kill(pid, SIGTERM);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGTERM);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("annotate: interrupted by signal 15; every run recorded so far stays in " +
                                   dir.Db() + ": run the same command again to resume"));
}

TEST_CASE("a sequence name longer than a file name allows still gets its derived files", "[farm]") {
  const FarmDir dir("long-name", {}, kSmallConfig);
  const std::string name(250, 'n');
  fs::create_directory_symlink(SmallSequence("late-mover"), dir.root / "dataset" / name);
  const CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE(Database(dir.Db(), Database::Mode::kReadOnly).FindLabel(name));
}
