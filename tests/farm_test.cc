// The farm end to end: `maskfarm annotate` as a user runs it, killed, resumed, fed bad input and
// bad SLAMs.
#include "annotator/farm_config.h"
#include "db/database.h"
#include "run_command.h"
#include "skip.h"
#include "slam_runner/command_backend.h"
#include "slam_runner/masked_view.h"
#include "orbvo/options.h"
#include "dataset/sequence_reader.h"
#include "farm_fixture.h"
#include "test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <signal.h>
#include <sqlite3.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

using namespace maskfarm;
namespace fs = std::filesystem;
using namespace maskfarm_test;

TEST_CASE("annotate labels every sequence and records every run", "[farm]") {
  const FarmDir dir("basic", {"late-mover", "two-class"}, kSmallConfig);
  const CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  const Database db(dir.Db(), Database::Mode::kReadOnly);
  REQUIRE(db.IntegrityOk());
  const auto sequences = db.Sequences();
  REQUIRE(sequences.size() == 2);
  for (const auto& s : sequences) {
    REQUIRE(s.stage == SequenceStage::kLabelled);
    const auto candidates = db.Candidates(s.name);
    // 8 samples, 3 baselines (never, always, the label) and the candidates, 2 runs each; the
    // refinement's moves, 2 runs each, within its budget (samples x runs); then the held-out
    // label, never, always and oracle, 2 runs each.
    std::map<RunKind, size_t> kinds;
    for (const auto& run : db.Runs(s.name)) ++kinds[run.kind];
    REQUIRE(kinds[RunKind::kSample] == 2 * 8);
    REQUIRE(kinds[RunKind::kBaseline] == 2 * 3);
    REQUIRE(kinds[RunKind::kCandidate] == 2 * candidates.size());
    REQUIRE(kinds[RunKind::kHeldOut] == 2 * 4);
    REQUIRE(kinds[RunKind::kRefinement] % 2 == 0);
    REQUIRE(kinds[RunKind::kRefinement] >= 2);  // at least the selected label
    REQUIRE(kinds[RunKind::kRefinement] <= 8 * 2);
    REQUIRE(db.RColumns(s.name).size() == s.classes.size());
    REQUIRE(db.FindLabel(s.name).has_value());
  }
  const CommandResult exported = RunMaskfarm("export --db " + dir.Db() + " --out " + (dir.root / "json").string());
  REQUIRE(exported.exit_code == 0);
  std::ifstream in(dir.root / "json" / "two-class.json");
  const auto j = nlohmann::json::parse(in);
  // One column order for the whole export: late-mover's "dynamic" first (sequences by name).
  REQUIRE(j["classes"] == nlohmann::json({"dynamic", "car", "person"}));
  REQUIRE(j["sequence_classes"] == nlohmann::json({"car", "person"}));
  REQUIRE(j["labels"].size() == 90);
  REQUIRE(j["labels"][0].size() == 3);
  REQUIRE(j["labels"][0][0].is_null());
  REQUIRE(j["stamps"].size() == 90);
  for (const char* what : {"label", "no_mask", "full_mask", "oracle"}) {
    REQUIRE(j["scores"][what]["runs"] == 2);  // held out
    REQUIRE(j["scores"][what].contains("usm"));
  }
  REQUIRE(j["scores"]["label"]["in_sample"]["runs"] == 2);
  REQUIRE(RunMaskfarm("export --db " + dir.Db() + " --out " + (dir.root / "npy").string() +
                      " --format npy --training-index").exit_code == 0);
  REQUIRE(fs::file_size(dir.root / "npy" / "two-class.npy") == 128 + 90 * 3);
  const auto index = nlohmann::json::parse(std::ifstream(dir.root / "npy" / "two-class.index.json"));
  REQUIRE(index["samples"].size() == 90 - 49);
  REQUIRE(index["samples"][0].size() == 50);
  REQUIRE(index["samples"][0].back() == 49);
  const CommandResult status = RunMaskfarm("status --db " + dir.Db() + " --json");
  REQUIRE(status.exit_code == 0);
  REQUIRE_THAT(status.out, Catch::Contains("\"stage\":\"labelled\""));
  REQUIRE(RunMaskfarm("report --db " + dir.Db() + " --out " + (dir.root / "report").string()).exit_code == 0);
  REQUIRE(fs::exists(dir.root / "report" / "report.md"));
  REQUIRE(cv::imread((dir.root / "report" / "two-class.png").string()).cols == 1000);
}

TEST_CASE("the result does not depend on --jobs", "[farm]") {
  const FarmDir dir("jobs", {"late-mover"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db("one.sqlite"), 1)).exit_code == 0);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db("two.sqlite"), 2)).exit_code == 0);
  REQUIRE(Fingerprint(dir.Db("one.sqlite")) == Fingerprint(dir.Db("two.sqlite")));
}

TEST_CASE("killed with SIGKILL at chosen points and resumed, the job ends as an uninterrupted one", "[farm]") {
  const FarmDir dir("kill", {"late-mover", "two-class"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db("reference.sqlite"))).exit_code == 0);
  std::map<std::string, double> committed;  // run key -> its recorded duration, before a kill
  bool interrupted_a_sequence = false;
  // Each job is killed right after it commits its Nth run (a test hook in the coordinator): inside
  // the first stage, at a stage boundary (20 = every sample and baseline run of late-mover), in
  // the candidates, and in the second sequence. The points are events, not times.
  for (const int n : {1, 19, 7, 25}) {
    const CommandResult killed = RunMaskfarmWith("MASKFARM_TEST_KILL_AFTER_RUNS=" + std::to_string(n),
                                                 dir.Args(dir.Db()));
    INFO("kill after " << n << " runs: " << killed.out);
    REQUIRE(killed.signal == SIGKILL);
    const Database db(dir.Db(), Database::Mode::kReadOnly);
    REQUIRE(db.IntegrityOk());
    for (const auto& s : db.Sequences()) {
      interrupted_a_sequence |= s.stage != SequenceStage::kLabelled;
      for (const auto& r : db.Runs(s.name)) {
        const std::string key = s.name + RunKindName(r.kind) + r.item + std::to_string(r.repetition);
        // A committed run is never run again: its row keeps the duration it was first stored with.
        if (committed.count(key)) REQUIRE(committed[key] == r.seconds);
        committed[key] = r.seconds;
      }
    }
  }
  REQUIRE(interrupted_a_sequence);
  REQUIRE(committed.size() == 1 + 19 + 7 + 25);
  const CommandResult final_run = RunMaskfarm(dir.Args(dir.Db()));
  INFO(final_run.out);
  REQUIRE(final_run.exit_code == 0);
  REQUIRE(Fingerprint(dir.Db()) == Fingerprint(dir.Db("reference.sqlite")));
}

TEST_CASE("killed with SIGKILL during refinement and during held-out evaluation, resumed to the same label", "[farm]") {
  const FarmDir dir("kill-late-stages", {"late-mover"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db("reference.sqlite"))).exit_code == 0);
  auto runs_of = [&](RunKind kind) {
    long n = 0;
    for (const auto& r : Database(dir.Db(), Database::Mode::kReadOnly).Runs("late-mover")) n += r.kind == kind;
    return n;
  };
  // The first job dies after its 4th refinement run (every earlier stage done), the second after
  // its 2nd held-out run (the rest of the refinement done).
  for (const auto& [kind, n] : {std::pair{RunKind::kRefinement, 4L}, std::pair{RunKind::kHeldOut, 2L}}) {
    const std::string point = RunKindName(kind) + ":" + std::to_string(n);
    const CommandResult killed = RunMaskfarmWith("MASKFARM_TEST_KILL_AFTER_RUNS=" + point, dir.Args(dir.Db()));
    INFO("kill at " << point << ": " << killed.out);
    REQUIRE(killed.signal == SIGKILL);
    REQUIRE(Database(dir.Db(), Database::Mode::kReadOnly).IntegrityOk());
    REQUIRE(runs_of(kind) == n);
    REQUIRE(Database(dir.Db(), Database::Mode::kReadOnly).Sequences().at(0).stage != SequenceStage::kLabelled);
  }
  REQUIRE(RunMaskfarm(dir.Args(dir.Db())).exit_code == 0);
  REQUIRE(Fingerprint(dir.Db()) == Fingerprint(dir.Db("reference.sqlite")));
}

TEST_CASE("bad configs and data: one-line errors, and the database stays as it was", "[farm]") {
  const FarmDir dir("bad", {"late-mover"}, R"({"samples": 8, "runs": 2, "k0": 10, "k1": 10, "colour": 1})");
  CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("farm.json: unknown key 'colour'"));
  REQUIRE_FALSE(fs::exists(dir.Db()));
  std::ofstream(dir.root / "farm.json") << R"({"samples": 8, "runs": 2, "k0": 0, "k1": 10})";
  REQUIRE_THAT(RunMaskfarm(dir.Args(dir.Db())).out, Catch::Contains("k0 and k1 must be at least 1"));
  std::ofstream(dir.root / "farm.json") << R"({"samples": 8, "runs": 2, "k0": 100, "k1": 100})";
  r = RunMaskfarm(dir.Args(dir.Db()));
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("90 frames, fewer than min(k0, k1) = 100"));

  // A good run, then inputs that break: each leaves the database exactly as it was.
  std::ofstream(dir.root / "farm.json") << kSmallConfig;
  REQUIRE(RunMaskfarm(dir.Args(dir.Db())).exit_code == 0);
  const auto before = Counts(dir.Db());
  const std::string fingerprint = Fingerprint(dir.Db());

  std::ofstream(dir.root / "farm.json") << R"({"samples": 8, "runs": 3, "k0": 10, "k1": 10, "seed": 3})";
  r = RunMaskfarm(dir.Args(dir.Db()));
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("annotated with another runs; give --redo late-mover"));
  REQUIRE(Fingerprint(dir.Db()) == fingerprint);

  std::ofstream(dir.root / "farm.json") << kSmallConfig;
  // Read-only database file.
  fs::permissions(dir.Db(), fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  if (::geteuid() != 0) {  // root writes regardless of permissions: the file system case below
    r = RunMaskfarm(dir.Args(dir.Db()) + " --redo late-mover");
    REQUIRE(r.exit_code == 1);
  }
  fs::permissions(dir.Db(), fs::perms::owner_all);
  REQUIRE(Counts(dir.Db()) == before);
  // A database on a read-only file system (root cannot write there either).
  r = RunMaskfarm(dir.Args("/proc/maskfarm-test.sqlite"));
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("/proc/maskfarm-test.sqlite"));

  // Corrupt data: a frame that is no longer a PNG, and a missing mask folder's frame.
  const fs::path copy = dir.root / "dataset-copy";
  fs::create_directories(copy);
  fs::copy(SmallSequence("late-mover"), copy / "late-mover", fs::copy_options::recursive);
  const auto frames = ReadSequence((copy / "late-mover").string()).frames;
  std::ofstream(frames[40].image) << "garbage";
  r = RunMaskfarm("annotate " + copy.string() + " --db " + dir.Db() + " --config " +
                  (dir.root / "farm.json").string() + " --quiet --redo late-mover");
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains(fs::path(frames[40].image).filename().string() + ": missing or unreadable image"));
  fs::remove(frames[41].image);
  r = RunMaskfarm("annotate " + copy.string() + " --db " + dir.Db() + " --config " +
                  (dir.root / "farm.json").string() + " --quiet");
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains(": missing image"));
  REQUIRE(Counts(dir.Db()) == before);
  REQUIRE(Database(dir.Db(), Database::Mode::kReadOnly).IntegrityOk());
}

TEST_CASE("a database of another schema version is refused", "[farm]") {
  const fs::path path = fs::temp_directory_path() / "maskfarm_farm_test" / "v99.sqlite";
  fs::create_directories(path.parent_path());
  fs::remove(path);
  { Database db(path.string()); }
  {
    // Rewrite the header's user_version (offset 60, big-endian) as an older maskfarm would find it.
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(60);
    const char v99[4] = {0, 0, 0, 99};
    f.write(v99, 4);
  }
  const CommandResult r = RunMaskfarm("status --db " + path.string());
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("database schema version 99, this maskfarm reads version 3"));
}

TEST_CASE("the command backend runs an external SLAM: maskfarm slam itself", "[farm][command]") {
  const std::string command = std::string(MASKFARM_BINARY) +
                              " slam --sequence {sequence} --out {output} --seed {seed} --mode rgbd";
  const FarmDir dir("command", {"inversion"},
                    R"({"samples": 3, "runs": 1, "k0": 10, "k1": 10, "thresholds": [0.5],
                        "backend": {"type": "command", "command": ")" + command + R"("}})");
  const CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  const Database db(dir.Db(), Database::Mode::kReadOnly);
  const auto runs = db.Runs("inversion");
  REQUIRE(runs.size() >= 3 + 3);
  int tracked = 0;
  for (const auto& run : runs) {
    INFO(run.item << " " << RunStatusName(run.status) << " " << run.stderr_tail);
    // Ended as a SLAM run ends: with poses, or lost (masking everything leaves nothing to track).
    REQUIRE((run.status == RunStatus::kOk || (run.status == RunStatus::kLost && run.tracked == 0)));
    tracked += run.tracked;
  }
  REQUIRE(tracked > 0);
  // Masked images were rendered once per frame and class combination, into the cache.
  const Database reread(dir.Db(), Database::Mode::kReadOnly);
  REQUIRE(fs::exists(dir.Db() + ".work/inversion/" + reread.FindSequence("inversion")->data_hash +
                     "/masked-m4/00000001"));
}

TEST_CASE("an external SLAM that crashes, hangs or writes garbage is contained, recorded, and fails the sequence", "[farm][command]") {
  struct Case {
    const char* name;
    const char* command;
    const char* status;
  };
  for (const Case& c : {Case{"crash", "kill -SEGV $$", "crashed"},
                        Case{"hang", "sleep 30", "timeout"},
                        Case{"garbage", "echo this is not a trajectory > {output}", "failed"},
                        Case{"columns", "echo 1.5 2 3 > {output}", "failed"}}) {
    const FarmDir dir(std::string("faulty-") + c.name, {"late-mover"},
                      std::string(R"({"samples": 2, "runs": 1, "k0": 10, "k1": 10, "thresholds": [0.5],
                                     "run_timeout": 1, "retries": 1,
                                     "backend": {"type": "command", "command": ")") + c.command + R"("}})");
    const CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
    INFO(c.name << ": " << r.out);
    // Contained: one line per failed sequence and the job's error; never a crash of the farm.
    REQUIRE(r.exit_code == 1);
    REQUIRE_THAT(r.out, Catch::Contains("late-mover failed: 4 of 4 runs of stage samples did not end ok"));
    REQUIRE_THAT(r.out, Catch::Contains(std::string(" ") + c.status + " (exit "));
    const Database db(dir.Db(), Database::Mode::kReadOnly);
    REQUIRE(db.IntegrityOk());
    for (const auto& run : db.Runs("late-mover")) {
      REQUIRE(RunStatusName(run.status) == c.status);
      REQUIRE(run.tracked == 0);
      REQUIRE(run.score == 0.0);
      if (std::string(c.status) != "failed") REQUIRE(run.attempts == 2);  // retried once
      if (std::string(c.status) == "failed") REQUIRE_THAT(run.stderr_tail, Catch::Contains("trajectory"));
    }
    // Stopped where it failed, never labelled from runs that did not run.
    REQUIRE(db.FindSequence("late-mover")->stage == SequenceStage::kSampling);
    REQUIRE_THAT(db.FindSequence("late-mover")->failure, Catch::Contains(c.status));
    const CommandResult status = RunMaskfarm("status --db " + dir.Db() + " --json");
    REQUIRE_THAT(status.out, Catch::Contains("\"stage\":\"failed\""));
    REQUIRE_THAT(status.out, Catch::Contains("\"failed_in\":\"sampling\""));
  }
}

TEST_CASE("a SLAM program that cannot be started is an error, retried on resume, never a score", "[farm][command]") {
  // The config names a script that is not there yet: the shell says "not found" (exit 127).
  const fs::path root = fs::temp_directory_path() / "maskfarm_farm_test" / "missing-slam";
  const fs::path script = root / "slam.sh";
  const FarmDir dir("missing-slam", {"late-mover"},
                    R"({"samples": 2, "runs": 1, "k0": 10, "k1": 10, "thresholds": [0.5],
                        "backend": {"type": "command", "command": ")" + script.string() +
                        R"( {sequence} {output} {seed}"}})");
  const CommandResult missing = RunMaskfarm(dir.Args(dir.Db()));
  INFO(missing.out);
  REQUIRE(missing.exit_code == 1);
  REQUIRE_THAT(missing.out, Catch::Contains("4 of 4 runs of stage samples could not be done"));
  REQUIRE_THAT(missing.out, Catch::Contains("not found"));
  {
    const Database db(dir.Db(), Database::Mode::kReadOnly);
    for (const auto& run : db.Runs("late-mover")) {
      REQUIRE(run.status == RunStatus::kError);
      REQUIRE(run.attempts == 1);  // an error is not the SLAM's: no retries burnt on it
    }
    REQUIRE(db.FindSequence("late-mover")->stage == SequenceStage::kSampling);
  }
  // The program appears (installed, mounted): the same job, resumed, runs what could not run.
  std::ofstream(script) << "#!/bin/sh\nexec " << MASKFARM_BINARY
                        << " slam --sequence \"$1\" --out \"$2\" --seed \"$3\" --mode rgbd\n";
  fs::permissions(script, fs::perms::owner_all);
  const CommandResult resumed = RunMaskfarm(dir.Args(dir.Db()));
  INFO(resumed.out);
  REQUIRE(resumed.exit_code == 0);
  const Database db(dir.Db(), Database::Mode::kReadOnly);
  REQUIRE(db.FindSequence("late-mover")->stage == SequenceStage::kLabelled);
  REQUIRE(db.FindSequence("late-mover")->failure.empty());
  for (const auto& run : db.Runs("late-mover")) {
    REQUIRE((run.status == RunStatus::kOk || (run.status == RunStatus::kLost && run.tracked == 0)));
  }
}

TEST_CASE("masked images have no features inside the applied masks", "[farm][command]") {
  const Sequence sequence = ReadSequence(SmallSequence("inversion"));
  MaskedViewOptions options;
  options.cache_dir = (fs::temp_directory_path() / "maskfarm_masked_test").string();
  fs::remove_all(options.cache_dir);
  const int frame = 60;
  const std::string masked = MaskedImage(sequence, frame, 1u, options);
  REQUIRE(masked != sequence.frames[frame].image);
  REQUIRE(MaskedImage(sequence, frame, 1u, options) == masked);  // cached
  REQUIRE(MaskedImage(sequence, frame, 0u, options) == sequence.frames[frame].image);
  const cv::Mat mask = cv::imread(sequence.mask_files[0][frame], cv::IMREAD_GRAYSCALE);
  auto orb = cv::ORB::create(2000, 1.2f, 4, 19, 0, 2, cv::ORB::HARRIS_SCORE, 31, 10);
  std::vector<cv::KeyPoint> before, after;
  orb->detect(cv::imread(sequence.frames[frame].image), before);
  orb->detect(cv::imread(masked), after);
  auto inside = [&](const std::vector<cv::KeyPoint>& kps) {
    int n = 0;
    for (const auto& k : kps) n += mask.at<uint8_t>(cv::Point(k.pt)) != 0;
    return n;
  };
  REQUIRE(inside(before) > 100);
  REQUIRE(inside(after) < inside(before) / 20);
}

TEST_CASE("{masks}: a SLAM that takes masks sees the original images and one mask per masked frame", "[farm][command]") {
  const Sequence sequence = ReadSequence(SmallSequence("inversion"));
  const fs::path root = fs::temp_directory_path() / "maskfarm_mask_files_test";
  fs::remove_all(root);
  TemporalMask mask(sequence.Frames(), sequence.Classes());
  for (int f = 30; f < 70; ++f) mask.Set(f, 0, 1);
  CommandBackendOptions options;
  options.work_dir = (root / "runs").string();
  options.view.cache_dir = (root / "cache").string();
  options.view.mask_files = true;
  // The SLAM lists what it finds in {masks} and where the view's images lead, then runs.
  const fs::path seen = root / "seen.txt";
  options.command = "ls {masks} > " + seen.string() + "; readlink {sequence}/rgb/000040.png >> " + seen.string() +
                    "; cp {masks}/000040.png " + (root / "mask-40.png").string() + "; exec " + MASKFARM_BINARY +
                    " slam --sequence {sequence} --out {output} --seed {seed} --mode rgbd";
  fs::create_directories(options.work_dir);
  CommandBackend backend(options);
  const RunResult run = backend.Run(sequence, mask, 1);
  INFO(run.log_tail);
  REQUIRE(run.status == RunStatus::kOk);
  std::ifstream in(seen);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::vector<std::string> expected;
  for (int f = 30; f < 70; ++f) {
    const std::string& class_mask = sequence.mask_files[0][static_cast<size_t>(f)];
    if (class_mask.empty() || cv::countNonZero(cv::imread(class_mask, cv::IMREAD_GRAYSCALE)) == 0) continue;
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", f);
    expected.push_back(name);
  }
  REQUIRE(expected.size() > 20);
  REQUIRE(lines.size() == expected.size() + 1);
  REQUIRE(std::vector<std::string>(lines.begin(), lines.end() - 1) == expected);
  REQUIRE(lines.back() == sequence.frames[40].image);  // the original, not a filled copy
  // The mask: 255 on every pixel of the class's mask (and its dilation), 0 elsewhere.
  const cv::Mat file = cv::imread((root / "mask-40.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat cls = cv::imread(sequence.mask_files[0][40], cv::IMREAD_GRAYSCALE) != 0;
  REQUIRE(file.type() == CV_8U);
  REQUIRE(cv::countNonZero(file != 0 & file != 255) == 0);
  REQUIRE(cv::countNonZero(cls & (file == 0)) == 0);
  REQUIRE(cv::countNonZero(file) > cv::countNonZero(cls));
}

TEST_CASE("a view made with relative folders leads to its files: no mask silently missing", "[farm][command]") {
  const Sequence sequence = ReadSequence(SmallSequence("inversion"));
  const fs::path root = fs::temp_directory_path() / "maskfarm_relative_view_test";
  fs::remove_all(root);
  fs::create_directories(root / "here");
  TemporalMask mask(sequence.Frames(), sequence.Classes());
  for (int f = 30; f < 70; ++f) mask.Set(f, 0, 1);
  // The folders are given relative to root/here, as a user's --work may be.
  struct WorkingFolder {
    fs::path before = fs::current_path();
    ~WorkingFolder() { fs::current_path(before); }
  } restore;
  fs::current_path(root / "here");
  MaskedViewOptions options;
  options.cache_dir = "cache";
  for (const bool mask_files : {true, false}) {
    options.mask_files = mask_files;
    const std::string dir = mask_files ? "view-masks" : "view-filled";
    WriteSequenceView(sequence, mask, SensorMode::kRgbd, dir, options);
    int links = 0, masks = 0;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
      if (!entry.is_symlink()) continue;
      ++links;
      masks += entry.path().parent_path().filename() == "masks";
      INFO(entry.path() << " -> " << fs::read_symlink(entry.path()));
      REQUIRE(fs::read_symlink(entry.path()).is_absolute());
      REQUIRE(fs::exists(entry.path()));  // follows the link
    }
    REQUIRE(links >= 2 * sequence.Frames());  // rgb and depth
    if (mask_files) REQUIRE(masks > 20);
  }
}

TEST_CASE("a database from another orbvo results version is refused on resume, saying so, and left as it was",
          "[farm]") {
  const FarmDir dir("orbvo_results_version", {"late-mover"}, kSmallConfig);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db())).exit_code == 0);
  // What a database made before orbvo's results last changed records: the same config, another
  // hash (FarmConfig::Hash with the older kOrbvoResultsVersion).
  const FarmConfig config = FarmConfig::FromFile((dir.root / "farm.json").string());
  const std::string older = config.Hash(kOrbvoResultsVersion - 1);
  {
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open(dir.Db().c_str(), &db) == SQLITE_OK);
    const std::string sql = "UPDATE sequences SET config_hash = '" + older + "'";
    REQUIRE(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) == SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string fingerprint = Fingerprint(dir.Db());
  const CommandResult r = RunMaskfarm(dir.Args(dir.Db()));
  INFO(r.out);
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("late-mover was annotated with another version of maskfarm, "
                                      "whose runs differ for the same config; give --redo late-mover"));
  REQUIRE(Fingerprint(dir.Db()) == fingerprint);
}

TEST_CASE("a full disk stops the job with a clear message, and the database stays as it was", "[farm]") {
  const fs::path mount = fs::temp_directory_path() / "maskfarm_full_disk";
  fs::create_directories(mount);
  if (::geteuid() != 0 || std::system(("mount -t tmpfs -o size=6m tmpfs " + mount.string() + " 2>/dev/null").c_str()) != 0) {
    MASKFARM_SKIP("mounting a small tmpfs needs root and mount(8)");
    return;
  }
  struct Unmount {
    fs::path path;
    ~Unmount() { std::system(("umount " + path.string()).c_str()); }
  } unmount{mount};
  const FarmDir dir("full", {"late-mover", "two-class"}, kSmallConfig);
  const std::string db = (mount / "labels.sqlite").string();
  REQUIRE(RunMaskfarm(dir.Args(db) + " --sequences late-mover").exit_code == 0);
  {
    // Fill what is left, then give back a little: enough to open the database, not to go on.
    std::ofstream filler(mount / "filler", std::ios::binary);
    const std::string block(64 * 1024, '\0');
    while (filler.write(block.data(), static_cast<std::streamsize>(block.size()))) {
    }
  }
  fs::resize_file(mount / "filler", fs::file_size(mount / "filler") - 256 * 1024);
  const auto before = Counts(db);
  const CommandResult r = RunMaskfarm(dir.Args(db));
  INFO(r.out);
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("disk full") || Catch::Contains("No space left") ||
                          Catch::Contains("database or disk is full"));
  REQUIRE(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  REQUIRE(Counts(db) == before);
  REQUIRE(Database(db, Database::Mode::kReadOnly).IntegrityOk());
}

TEST_CASE("odd paths reach an external SLAM as one word each, and nothing in them is executed", "[farm][command]") {
  const fs::path base = fs::temp_directory_path() / "maskfarm_farm_test" / "odd-paths";
  fs::remove_all(base);
  for (const std::string folder : {"dir with space", "it's here", "x$(touch PWNED)"}) {
    const fs::path root = base / folder;
    fs::create_directories(root / "data set");
    fs::create_directory_symlink(SmallSequence("late-mover"), root / "data set" / "late mover");
    // The recipe of docs/orbslam2.md: the SLAM runs in {workdir}, reading {list} and {sequence}.
    const std::string command = "cd {workdir} && test -f {list} && test -d \\\"$MASKFARM_SEQUENCE\\\" && " +
                                std::string(MASKFARM_BINARY) +
                                " slam --sequence {sequence} --out {output} --seed {seed} --mode rgbd";
    std::ofstream(root / "farm json") << R"({"samples": 2, "runs": 1, "k0": 10, "k1": 10, "thresholds": [0.5],
        "backend": {"type": "command", "command": ")" + command + R"("}})";
    // A relative --db, from inside the odd folder.
    const CommandResult r =
        RunMaskfarmWith("cd " + ShellQuote(root.string()) + " &&",
                        "annotate 'data set' --db 'labels db.sqlite' --config 'farm json' --jobs 2 --quiet");
    INFO(folder << ": " << r.out);
    REQUIRE(r.exit_code == 0);
    const Database db((root / "labels db.sqlite").string(), Database::Mode::kReadOnly);
    const auto runs = db.Runs("late mover");
    REQUIRE(runs.size() >= 6);
    int tracking_runs = 0;
    for (const auto& run : runs) {
      INFO(run.item << ": " << run.stderr_tail);
      REQUIRE((run.status == RunStatus::kOk || (run.status == RunStatus::kLost && run.tracked == 0)));
      tracking_runs += run.tracked > 0;
    }
    // The SLAM's trajectories came back through the odd paths. (A sampled mask may leave orbvo no
    // trajectory: a reset whose new map starts late, as ORB-SLAM2's.)
    REQUIRE(tracking_runs > 0);
  }
  for (const auto& entry : fs::recursive_directory_iterator(base)) REQUIRE(entry.path().filename() != "PWNED");
  REQUIRE_FALSE(fs::exists("PWNED"));
}

namespace {

// Processes whose parent is this one (orphans come here: the test makes itself a subreaper).
std::vector<pid_t> Children() {
  std::vector<pid_t> children;
  const std::string self = std::to_string(::getpid());
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    std::istringstream fields(line.substr(line.rfind(')') + 2));
    std::string state, ppid;
    fields >> state >> ppid;
    if (ppid == self && state != "Z") children.push_back(std::stoi(name));
  }
  while (::waitpid(-1, nullptr, WNOHANG) > 0) {
  }
  return children;
}

}  // namespace

TEST_CASE("no process a run started outlives a coordinator killed with SIGKILL", "[farm][command]") {
  REQUIRE(::prctl(PR_SET_CHILD_SUBREAPER, 1) == 0);
  const fs::path started = fs::temp_directory_path() / "maskfarm_farm_test" / "orphans-started";
  fs::remove(started);
  // A SLAM that starts a child of its own and hangs: the shell, `sleep`, and a background `sleep`.
  const FarmDir dir("orphans", {"late-mover"},
                    R"({"samples": 2, "runs": 1, "k0": 10, "k1": 10, "run_timeout": 600,
                        "backend": {"type": "command", "command": "sleep 300 & echo $$ >> )" +
                        started.string() + R"(; sleep 300"}})");
  const pid_t coordinator = SpawnMaskfarm(dir.Args(dir.Db()));
  // Event: both workers' SLAMs have started (they append their shell's pid).
  for (int i = 0; i < 6000; ++i) {
    std::ifstream in(started);
    const long lines = std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n');
    if (lines >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(fs::exists(started));
  ::kill(coordinator, SIGKILL);
  REQUIRE(::waitpid(coordinator, nullptr, 0) == coordinator);
  std::vector<pid_t> left = Children();
  for (int i = 0; i < 200 && !left.empty(); ++i) {  // up to 2 s for the kills to land
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    left = Children();
  }
  for (pid_t pid : left) {  // leave nothing behind, even when failing
    const pid_t group = ::getpgid(pid);
    if (group > 1 && group != ::getpgrp()) ::kill(-group, SIGKILL);
    ::kill(pid, SIGKILL);
  }
  INFO(left.size() << " descendant(s) outlived the coordinator");
  REQUIRE(left.empty());
}

TEST_CASE("the data's identity is its content: a changed ground truth is noticed, and --redo clears derived files", "[farm]") {
  const FarmDir dir("identity", {}, kSmallConfig);
  const fs::path sequence = dir.root / "dataset" / "late-mover";
  fs::copy(SmallSequence("late-mover"), sequence, fs::copy_options::recursive);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db())).exit_code == 0);
  const std::string fingerprint = Fingerprint(dir.Db());

  // One digit of the ground truth, same file size, same names: different data.
  std::string text;
  {
    std::ifstream in(sequence / "groundtruth.txt");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const size_t digit = text.find_first_of("123456789", text.find('\n', text.rfind('#')) + 3);
  REQUIRE(digit != std::string::npos);
  text[digit] = text[digit] == '9' ? '8' : static_cast<char>(text[digit] + 1);
  std::ofstream(sequence / "groundtruth.txt") << text;
  const CommandResult changed = RunMaskfarm(dir.Args(dir.Db()));
  REQUIRE(changed.exit_code == 1);
  REQUIRE_THAT(changed.out, Catch::Contains("the data of sequence late-mover"));
  REQUIRE(Fingerprint(dir.Db()) == fingerprint);

  // --redo starts again from the data as it is now, without the files derived from the old.
  const fs::path work = dir.Db() + ".work";
  fs::create_directories(work / "late-mover" / "stale");
  std::ofstream(work / "cache" / "late-mover-rgbd-stale.features") << "stale";
  const CommandResult redone = RunMaskfarm(dir.Args(dir.Db()) + " --redo late-mover");
  INFO(redone.out);
  REQUIRE(redone.exit_code == 0);
  REQUIRE_FALSE(fs::exists(work / "late-mover" / "stale"));
  REQUIRE_FALSE(fs::exists(work / "cache" / "late-mover-rgbd-stale.features"));
  REQUIRE(Database(dir.Db(), Database::Mode::kReadOnly).FindSequence("late-mover")->stage == SequenceStage::kLabelled);
}
