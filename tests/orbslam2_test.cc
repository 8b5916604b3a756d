// Real ORB-SLAM2 in the farm: built from ../shared/orbslam2 by the orbslam2_kit fixture
// (bench/orbslam2_kit.sh, into the cache outside the clone), with the server adapter
// (adapters/orbslam2). CTest runs every case here as one test, one case after another, so that
// nothing here runs two ORB-SLAM2 jobs at once.
#include "annotator/planned_run.h"
#include "core/statistics.h"
#include "dataset/sequence_reader.h"
#include "db/database.h"
#include "farm_fixture.h"
#include "run_command.h"
#include "skip.h"
#include "slam_runner/masked_view.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

using namespace maskfarm;
using namespace maskfarm_test;

namespace {

std::string KitDestination() {
  std::ifstream in(MASKFARM_ORBSLAM2_KIT_FILE);
  std::string dest;
  std::getline(in, dest);
  return dest;
}

// The kit's backend config (masks.json: rgbd_tum taking {masks}; server.json: the adapter) with
// a small annotation around it.
std::string FarmConfigWith(const std::string& backend_file) {
  std::ifstream in(backend_file);
  nlohmann::json config = nlohmann::json::parse(in);
  config.update(nlohmann::json{{"samples", 4}, {"runs", 2}, {"k0", 10}, {"k1", 10}, {"refine_budget", 4},
                               {"seed", 1}});
  return config.dump();
}

// Scores of every run of an item, over the baseline and held-out runs.
std::map<std::string, std::vector<double>> ItemScores(const std::string& db) {
  std::map<std::string, std::vector<double>> scores;
  for (const RunRecord& r : Database(db, Database::Mode::kReadOnly).Runs("late-mover-near")) {
    if (r.kind == RunKind::kBaseline || r.kind == RunKind::kHeldOut) scores[r.item].push_back(r.score);
  }
  return scores;
}

// Whether half the runs of one way or the other lie within tolerance of a middle run of the other
// way (of an even count, either of the two). ORB-SLAM2's runs of one mask are not one value: under
// load some unmasked runs follow the mover further (0.23 against 0.33), so a middle run lands on
// either mode, and two medians can differ by more than the runs of the one outcome they share.
// The middle runs, not their mean: with two runs in each mode the mean lies between the modes,
// near no run (2026-12-21: 0.202 0.331 0.324 0.231 against 0.209 0.216 0.329 0.323).
bool ShareTypicalRun(const std::vector<double>& a, const std::vector<double>& b, double tolerance) {
  auto half_near = [tolerance](const std::vector<double>& runs, double typical) {
    const auto near = std::count_if(runs.begin(), runs.end(), [&](double s) { return std::abs(s - typical) <= tolerance; });
    return 2 * near >= static_cast<long>(runs.size());
  };
  auto near_a_middle_run = [&](const std::vector<double>& runs, std::vector<double> other) {
    std::sort(other.begin(), other.end());
    const size_t n = other.size();
    return n > 0 && (half_near(runs, other[(n - 1) / 2]) || half_near(runs, other[n / 2]));
  };
  return near_a_middle_run(a, b) || near_a_middle_run(b, a);
}

// A fresh folder `root` with ROOT/dataset/SCENARIO rendered at scene seed 9191 (no reference,
// tuning or test scene of the benches uses it).
void RenderScene(const fs::path& root, const std::string& scenario, int frames,
                 SensorMode mode = SensorMode::kRgbd) {
  fs::remove_all(root);
  fs::create_directories(root / "dataset");
  synth::ScenarioOptions scene;
  scene.name = scenario;
  scene.seed = 9191;
  scene.frames = frames;
  scene.mode = mode;
  RenderOnce(scene, root / "dataset" / scenario);
}

// Annotates ROOT/dataset into ROOT/labels.sqlite with the kit's backend config `backend_file`
// and one run per mask, no refinement, `samples` samples of E(l, 20, 20); requires that it
// succeeds and returns the database's path.
std::string AnnotateWithKit(const fs::path& root, const std::string& backend_file, int samples) {
  std::ifstream in(backend_file);
  nlohmann::json config = nlohmann::json::parse(in);
  config.update(nlohmann::json{{"samples", samples}, {"runs", 1}, {"k0", 20}, {"k1", 20}, {"refine_budget", 0},
                               {"seed", 1}});
  std::ofstream(root / "farm.json") << config.dump();
  const std::string db = (root / "labels.sqlite").string();
  const CommandResult r = RunMaskfarm("annotate " + (root / "dataset").string() + " --db " + db + " --config " +
                                      (root / "farm.json").string() + " --jobs 2 --quiet");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  return db;
}

}  // namespace

TEST_CASE("ORB-SLAM2 from the kit labels a 60-frame sequence through the command backend, and the server adapter scores as it does",
          "[orbslam2]") {
  const std::string dest = KitDestination();
  if (dest.empty()) {
    MASKFARM_SKIP("no ORB-SLAM2 kit (../shared/orbslam2) to build from");
    return;
  }
  const fs::path root = fs::temp_directory_path() / "maskfarm_orbslam2_test";
  RenderScene(root, "late-mover-near", 60);

  std::map<std::string, std::map<std::string, std::vector<double>>> scores;
  for (const char* way : {"masks", "server"}) {
    std::ofstream(root / (std::string(way) + ".json")) << FarmConfigWith(dest + "/maskfarm/" + way + ".json");
    const std::string db = (root / (std::string(way) + ".sqlite")).string();
    const CommandResult r = RunMaskfarm("annotate " + (root / "dataset").string() + " --db " + db + " --config " +
                                        (root / (std::string(way) + ".json")).string() + " --jobs 2 --quiet");
    INFO(way << ": " << r.out);
    REQUIRE(r.exit_code == 0);
    const Database d(db, Database::Mode::kReadOnly);
    REQUIRE(d.FindSequence("late-mover-near")->stage == SequenceStage::kLabelled);
    REQUIRE(d.FindLabel("late-mover-near"));
    int tracked_runs = 0;
    for (const RunRecord& run : d.Runs("late-mover-near")) tracked_runs += run.tracked > 0;
    REQUIRE(tracked_runs > 0);  // ORB-SLAM2 ran and tracked
    scores[way] = ItemScores(db);
  }
  // The same SLAM two ways: never and always mask (baseline and held-out seeds, 4 runs each)
  // score alike, and in both ways the masks take ORB-SLAM2 off the mover (0.33 against 0.77 here).
  for (const char* way : {"masks", "server"}) {
    INFO(way << ": never " << Median(scores[way][kNoMaskItem]) << ", always " << Median(scores[way][kFullMaskItem]));
    REQUIRE(Median(scores[way][kFullMaskItem]) > Median(scores[way][kNoMaskItem]) + 0.2);
  }
  for (const char* item : {kNoMaskItem, kFullMaskItem}) {
    std::ostringstream runs;
    for (const char* way : {"masks", "server"}) {
      runs << way << ":";
      for (double s : scores[way][item]) runs << " " << s;
      runs << "  ";
    }
    INFO(item << ": " << runs.str());
    REQUIRE(scores["masks"][item].size() == 4);
    REQUIRE(scores["server"][item].size() == 4);
    REQUIRE(ShareTypicalRun(scores["masks"][item], scores["server"][item], 0.03));
  }
}

// ORB-SLAM2 resets itself when it loses a young map and keeps its motion model; the frame after
// the new map then crashes it (adapters/orbslam2, ForgetMotionModel). Two-class's masks leave few
// features and lose young maps often: before the adapter forgot the motion model, 10 of 12 sample
// runs of this scene and config crashed, with the server and with the kit's rgbd_tum alike.
TEST_CASE("ORB-SLAM2's own reset within a run does not crash the server adapter", "[orbslam2]") {
  const std::string dest = KitDestination();
  if (dest.empty()) {
    MASKFARM_SKIP("no ORB-SLAM2 kit (../shared/orbslam2) to build from");
    return;
  }
  const fs::path root = fs::temp_directory_path() / "maskfarm_orbslam2_reset_test";
  RenderScene(root, "two-class", 120);
  const std::string db = AnnotateWithKit(root, dest + "/maskfarm/server.json", 6);
  int samples = 0;
  for (const RunRecord& run : Database(db, Database::Mode::kReadOnly).Runs("two-class")) {
    if (run.kind != RunKind::kSample) continue;
    ++samples;
    INFO("sample " << run.item << ": " << run.stderr_tail);
    // Ended, whether or not it tracked (a mask may lose ORB-SLAM2 for good): not crashed.
    CHECK((run.status == RunStatus::kOk || run.status == RunStatus::kLost));
  }
  REQUIRE(samples == 6);
}

// ORB-SLAM2's examples save a monocular run's keyframes only (SaveKeyFrameTrajectoryTUM), so the
// tracking rate counted keyframes: at most 0.125 over the 570 runs of the first monocular
// references, which made every mask score near 0. The adapter saves every tracked frame.
TEST_CASE("the server adapter's monocular runs have a pose for every frame they track, not for keyframes only", "[orbslam2]") {
  const std::string dest = KitDestination();
  if (dest.empty()) {
    MASKFARM_SKIP("no ORB-SLAM2 kit (../shared/orbslam2) to build from");
    return;
  }
  const fs::path root = fs::temp_directory_path() / "maskfarm_orbslam2_mono_test";
  RenderScene(root, "static-start", 120, SensorMode::kMono);
  const std::string db = AnnotateWithKit(root, dest + "/maskfarm/server-mono.json", 2);
  // Whether ORB-SLAM2's monocular initialiser starts is partly chance (docs/orbslam2.md), so the
  // best of the annotation's runs: on the references' static-start-301 and -304 it tracks 0.63-0.79
  // of the frames, and keyframes alone were never more than 15 of 120.
  double best_rate = 0;
  for (const RunRecord& run : Database(db, Database::Mode::kReadOnly).Runs("static-start")) {
    best_rate = std::max(best_rate, run.tracking_rate);
  }
  REQUIRE(best_rate > 0.4);
}

// A relative cache folder once left the views' mask links leading nowhere, and the adapter,
// finding no mask, tracked those frames unmasked: unmasked runs, scored as masked ones.
TEST_CASE("the server adapter fails a run whose view lists a mask it cannot read", "[orbslam2]") {
  const std::string dest = KitDestination();
  if (dest.empty()) {
    MASKFARM_SKIP("no ORB-SLAM2 kit (../shared/orbslam2) to build from");
    return;
  }
  const fs::path root = fs::temp_directory_path() / "maskfarm_orbslam2_mask_link_test";
  fs::remove_all(root);
  const Sequence sequence = ReadSequence(SmallSequence("inversion"));
  TemporalMask mask(sequence.Frames(), sequence.Classes());
  for (int f = 30; f < 70; ++f) mask.Set(f, 0, 1);
  MaskedViewOptions options;
  options.cache_dir = (root / "cache").string();
  options.mask_files = true;
  const SequenceView view =
      WriteSequenceView(sequence, mask, SensorMode::kRgbd, (root / "view").string(), options);
  const fs::path broken = root / "view" / "masks" / "000040.png";
  REQUIRE(fs::is_symlink(broken));
  fs::remove(broken);
  fs::create_symlink(root / "nowhere.png", broken);
  std::ifstream in(dest + "/maskfarm/server.json");
  const std::string server = nlohmann::json::parse(in).at("backend").at("command");
  const std::string run_line = "maskfarm run\\t1\\t" + view.directory + "\\t" + view.list + "\\t" +
                               (root / "trajectory.txt").string() + "\\n";
  const CommandResult r = RunCommand("printf '" + run_line + "' | " + server);
  INFO(r.out);
  REQUIRE(r.out.find("maskfarm ready") != std::string::npos);
  REQUIRE(r.out.find("maskfarm failed " + broken.string()) != std::string::npos);
  REQUIRE(!fs::exists(root / "trajectory.txt"));
}
