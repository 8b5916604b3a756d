// External SLAMs without the waste: time-compressed views for SLAMs that sleep to the stamps, and
// the server backend (one process per worker, run after run on a line protocol), with the same
// crash, hang and garbage handling as one process per run.
#include "dataset/sequence_reader.h"
#include "evaluation/trajectory_io.h"
#include "slam_runner/command_backend.h"
#include "slam_runner/server_backend.h"
#include "farm_fixture.h"
#include "run_command.h"
#include "test_data.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace maskfarm;
namespace fs = std::filesystem;

namespace {

CommandBackendOptions Options(const std::string& name, const std::string& command) {
  const fs::path dir = fs::temp_directory_path() / "maskfarm_external_slam_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  CommandBackendOptions o;
  o.command = command;
  o.work_dir = (dir / "runs").string();
  o.view.cache_dir = (dir / "masked").string();
  o.mode = SensorMode::kRgbd;
  o.timeout_seconds = 60;
  return o;
}

// A server written in sh: `body` runs after it said it is ready.
std::string ShServer(const std::string& name, const std::string& body) {
  const fs::path script = fs::temp_directory_path() / "maskfarm_external_slam_test" / (name + ".sh");
  fs::create_directories(script.parent_path());
  std::ofstream(script) << "echo 'maskfarm ready'\n" << body << "\n";
  return "sh " + script.string();
}

std::string Poses(const RunResult& run) {
  std::string out;
  for (const auto& f : run.frames) {
    out += f.tracked ? std::to_string(f.camera_to_world.translation().x()) + "\n" : "-\n";
  }
  return out;
}

}  // namespace

TEST_CASE("a time-scaled view lists the stamps compressed about the first one", "[external]") {
  const Sequence sequence = ReadSequence(SmallSequence("inversion"));
  MaskedViewOptions options;
  options.cache_dir = (fs::temp_directory_path() / "maskfarm_external_slam_test" / "view-masked").string();
  options.time_scale = 40;
  const fs::path dir = fs::temp_directory_path() / "maskfarm_external_slam_test" / "view";
  fs::remove_all(dir);
  const TemporalMask none(sequence.Frames(), sequence.Classes(), 0);
  const SequenceView view = WriteSequenceView(sequence, none, SensorMode::kRgbd, dir.string(), options);
  const std::vector<double> listed = ReadFrameStamps((dir / "rgb.txt").string());
  REQUIRE(listed.size() == sequence.frames.size());
  const double t0 = sequence.frames.front().stamp;
  for (size_t i = 0; i < listed.size(); ++i) {
    CHECK(listed[i] == Approx(t0 + (sequence.frames[i].stamp - t0) / 40).margin(1e-9));
    CHECK(view.clock.Original(listed[i]) == Approx(sequence.frames[i].stamp).margin(1e-6));
  }
}

TEST_CASE("time_scale: a SLAM that sleeps to the stamps gives the same run", "[external]") {
  const Sequence sequence = ReadSequence(SmallSequence("inversion"));
  const std::string command = "perl " + std::string(MASKFARM_SOURCE_DIR) + "/tests/sleeping_slam.pl {list} {output}";
  const TemporalMask none(sequence.Frames(), sequence.Classes(), 0);
  CommandBackendOptions real_time = Options("sleeping-1", command), compressed = Options("sleeping-50", command);
  compressed.view.time_scale = 50;
  const RunResult slow = CommandBackend(real_time).Run(sequence, none, 1);
  const RunResult fast = CommandBackend(compressed).Run(sequence, none, 1);
  INFO(slow.log_tail << fast.log_tail);
  REQUIRE(slow.status == RunStatus::kOk);
  REQUIRE(fast.status == RunStatus::kOk);
  REQUIRE(slow.TrackedFrames() == sequence.Frames());  // every stamp mapped back onto its frame
  REQUIRE(Poses(fast) == Poses(slow));
}

TEST_CASE("the server backend: one server for many runs, the same runs as one process each", "[external]") {
  const Sequence sequence = ReadSequence(SmallSequence("inversion"));
  const std::string binary = MASKFARM_BINARY;
  CommandBackend each(Options("each", binary + " slam --sequence {sequence} --out {output} --seed {seed} --mode rgbd"));
  // Chatter on stdout before its answers is no protocol line, and is ignored.
  ServerBackend server(Options("server", "echo starting; exec " + binary + " slam --serve --mode rgbd"));
  // Masked long enough to lose the young map, short enough for a new one to start at once (a late
  // one would leave orbvo no trajectory to compare).
  TemporalMask some(sequence.Frames(), sequence.Classes(), 0);
  for (int f = 20; f < 24; ++f) some.Set(f, 0, 1);
  for (uint64_t seed : {1, 2}) {
    for (const TemporalMask& mask : {TemporalMask(sequence.Frames(), sequence.Classes(), 0), some}) {
      const RunResult a = each.Run(sequence, mask, seed), b = server.Run(sequence, mask, seed);
      INFO(a.log_tail << b.log_tail);
      REQUIRE(b.status == RunStatus::kOk);
      REQUIRE(b.TrackedFrames() > 0);
      REQUIRE(Poses(b) == Poses(a));
    }
  }
  REQUIRE(server.Starts() == 1);
}

TEST_CASE("a SLAM server that crashes, hangs, answers garbage or never starts costs one run", "[external]") {
  const Sequence sequence = ReadSequence(SmallSequence("inversion"));
  const TemporalMask none(sequence.Frames(), sequence.Classes(), 0);
  const std::string serve = std::string("exec ") + MASKFARM_BINARY + " slam --serve --mode rgbd";
  SECTION("it crashes in a run: that run is crashed, and the next one has a new server") {
    const fs::path marker = fs::temp_directory_path() / "maskfarm_external_slam_test" / "crashed-once";
    fs::remove(marker);
    ServerBackend server(Options("crash", "if [ -e '" + marker.string() + "' ]; then " + serve + "; fi; touch '" +
                                              marker.string() + "'; echo 'maskfarm ready'; read line; " +
                                              "echo dying >&2; kill -SEGV $$"));
    const RunResult crashed = server.Run(sequence, none, 1);
    CHECK(crashed.status == RunStatus::kCrashed);
    CHECK(crashed.exit_code == 128 + 11);
    CHECK_THAT(crashed.log_tail, Catch::Contains("the SLAM server ended") && Catch::Contains("dying"));
    const RunResult next = server.Run(sequence, none, 1);
    CHECK(next.status == RunStatus::kOk);
    CHECK(server.Starts() == 2);
  }
  SECTION("it hangs: killed at the run timeout") {
    CommandBackendOptions o = Options("hang", ShServer("hang", "read line; sleep 1000"));
    o.timeout_seconds = 3;
    ServerBackend server(o);
    const RunResult hung = server.Run(sequence, none, 1);
    CHECK(hung.status == RunStatus::kTimeout);
    CHECK_THAT(hung.log_tail, Catch::Contains("no answer within the run timeout"));
  }
  SECTION("it answers garbage, or says the run failed") {
    ServerBackend garbage(Options("garbage", ShServer("garbage", "read line; echo 'maskfarm bananas'")));
    const RunResult g = garbage.Run(sequence, none, 1);
    CHECK(g.status == RunStatus::kFailed);
    CHECK_THAT(g.log_tail, Catch::Contains("answered 'maskfarm bananas'"));
    ServerBackend failing(Options("failing", ShServer("failing", "read line; echo 'maskfarm failed no vocabulary'")));
    const RunResult f = failing.Run(sequence, none, 1);
    CHECK(f.status == RunStatus::kFailed);
    CHECK_THAT(f.log_tail, Catch::Contains("failed the run: no vocabulary"));
    ServerBackend done_without_file(Options("nofile", ShServer("nofile", "read line; echo 'maskfarm done'")));
    CHECK_THAT(done_without_file.Run(sequence, none, 1).log_tail, Catch::Contains("wrote no trajectory file"));
  }
  SECTION("it never gets ready, or cannot be found") {
    ServerBackend quits(Options("quits", "echo 'no vocabulary here' >&2; exit 4"));
    const RunResult q = quits.Run(sequence, none, 1);
    CHECK(q.status == RunStatus::kCrashed);
    CHECK(q.exit_code == 4);
    CHECK_THAT(q.log_tail, Catch::Contains("no vocabulary here"));
    ServerBackend missing(Options("missing", "/nonexistent/orbslam2-server"));
    const RunResult m = missing.Run(sequence, none, 1);
    CHECK(m.status == RunStatus::kError);
    CHECK(m.exit_code == 127);
  }
}

TEST_CASE("annotate with the server backend records the runs the command backend records", "[external][farm]") {
  const std::string binary = MASKFARM_BINARY;
  const std::string config = R"({"samples": 3, "runs": 1, "k0": 10, "k1": 10, "thresholds": [0.5], "backend": )";
  const maskfarm_test::FarmDir each("external-each", {"inversion"},
                                    config + R"({"type": "command", "command": ")" + binary +
                                        R"( slam --sequence {sequence} --out {output} --seed {seed} --mode rgbd"}})");
  const maskfarm_test::FarmDir served("external-served", {"inversion"},
                                      config + R"({"type": "server", "command": ")" + binary +
                                          R"( slam --serve --mode rgbd", "time_scale": 20}})");
  for (const auto* dir : {&each, &served}) {
    const CommandResult r = RunMaskfarm(dir->Args(dir->Db()));
    INFO(r.out);
    REQUIRE(r.exit_code == 0);
  }
  REQUIRE(maskfarm_test::Fingerprint(served.Db()) == maskfarm_test::Fingerprint(each.Db()));
  // One server per worker (2), each started once: one log each.
  int logs = 0;
  for (const auto& entry : fs::recursive_directory_iterator(served.Db() + ".work")) {
    logs += entry.path().filename().string().rfind("server-", 0) == 0;
  }
  REQUIRE(logs == 2);
}
