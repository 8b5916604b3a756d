// `maskfarm export` as a training run reads it: every row's files, one column order for all
// sequences, absent classes marked absent, labels without evidence marked so, and refusals that
// write nothing (issue 23).
#include "farm_fixture.h"
#include "run_command.h"
#include "test_data.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace maskfarm;
namespace fs = std::filesystem;
using namespace maskfarm_test;

namespace {

nlohmann::json ReadJson(const fs::path& path) { return nlohmann::json::parse(std::ifstream(path)); }

std::string ReadText(const fs::path& path) {
  std::stringstream text;
  text << std::ifstream(path).rdbuf();
  return text.str();
}

// A copy of the small late-mover with a class "ghost" whose masks are all empty: never present.
fs::path WithGhostClass(const fs::path& root) {
  const fs::path seq = root / "dataset" / "ghost-mover";
  fs::copy(SmallSequence("late-mover"), seq, fs::copy_options::recursive);
  fs::create_directories(seq / "masks" / "ghost");
  for (const auto& entry : fs::directory_iterator(seq / "masks" / "dynamic")) {
    const cv::Mat mask = cv::imread(entry.path().string(), cv::IMREAD_GRAYSCALE);
    cv::imwrite((seq / "masks" / "ghost" / entry.path().filename()).string(), cv::Mat::zeros(mask.size(), CV_8U));
  }
  return seq;
}

}  // namespace

TEST_CASE("export writes every row's files, one column order, and which labels are evidence", "[export]") {
  const FarmDir dir("export", {"two-class"}, kSmallConfig);
  WithGhostClass(dir.root);
  REQUIRE(RunMaskfarm(dir.Args(dir.Db())).exit_code == 0);
  const fs::path out = dir.root / "json";
  const CommandResult exported = RunMaskfarm("export --db " + dir.Db() + " --out " + out.string() +
                                             " --classes person,dynamic,car,bicycle --training-index");
  INFO(exported.out);
  REQUIRE(exported.exit_code == 0);
  REQUIRE_THAT(exported.out, Catch::Contains("ghost-mover: class ghost is not in --classes, left out"));

  const auto two = ReadJson(out / "two-class.json");
  REQUIRE(two["format"]["version"] == 2);
  REQUIRE_THAT(two["format"]["labels"].get<std::string>(), Catch::Contains("1 = mask class c"));
  REQUIRE(two["classes"] == nlohmann::json({"person", "dynamic", "car", "bicycle"}));
  REQUIRE(two["sequence_classes"] == nlohmann::json({"car", "person"}));
  REQUIRE(two["frames"].size() == 90);
  REQUIRE(two["labels"].size() == 90);
  for (const auto& row : two["labels"]) {
    REQUIRE(row.size() == 4);
    REQUIRE(row[1].is_null());  // the sequence has no "dynamic"
    REQUIRE(row[3].is_null());
    REQUIRE((row[0] == 0 || row[0] == 1));
  }
  REQUIRE(two["class_info"][1]["why_not"] == "absent");
  REQUIRE(two["class_info"][0]["informative"] == true);
  // The camera as the sequence's calibration.json gives it: what turns depth into image motion.
  const auto calibration = ReadJson(fs::path(two["root"].get<std::string>()) / "calibration.json");
  for (const char* key : {"width", "height", "fx", "fy", "cx", "cy", "depth_factor"}) {
    INFO(key);
    REQUIRE(two["camera"][key] == calibration[key]);
  }
  // Every row names files that exist; `present` says whether the class's mask has a pixel.
  int row_index = 0;
  for (const auto& row : two["frames"]) {
    REQUIRE(row["row"] == row_index++);
    REQUIRE(fs::exists(row["rgb"].get<std::string>()));
    REQUIRE(fs::exists(row["depth"].get<std::string>()));
    REQUIRE(row["masks"][1].is_null());
    const cv::Mat person = cv::imread(row["masks"][0].get<std::string>(), cv::IMREAD_GRAYSCALE);
    REQUIRE(row["present"][0] == static_cast<int>(cv::countNonZero(person) > 0));
  }
  REQUIRE(two["frames"][0]["list_line"].get<int>() >= 1);

  // Without --classes in its order, ghost-mover's "ghost" is never present: not evidence.
  const fs::path all = dir.root / "all";
  REQUIRE(RunMaskfarm("export --db " + dir.Db() + " --out " + all.string()).exit_code == 0);
  const auto ghost = ReadJson(all / "ghost-mover.json");
  REQUIRE(ghost["classes"] == nlohmann::json({"dynamic", "ghost", "car", "person"}));
  REQUIRE(ghost["class_info"][1]["informative"] == false);
  REQUIRE(ghost["class_info"][1]["why_not"] == "never present");
  REQUIRE(ghost["class_info"][1]["present_frames"] == 0);
  const auto manifest = ReadJson(all / "export.json");
  REQUIRE(manifest["sequences"].size() == 2);
  REQUIRE(manifest["sequences"][0]["name"] == "ghost-mover");
  REQUIRE(manifest["sequences"][0]["informative"]["ghost"] == false);
  REQUIRE(manifest["sequences"][0]["files"] == nlohmann::json({"ghost-mover.json"}));

  const auto index = ReadJson(out / "two-class.index.json");
  REQUIRE_THAT(index["rows"].get<std::string>(), Catch::Contains("export rows"));

  // NumPy: int8, -1 where the sequence has no such class; CSV: a label, presence and mask file
  // column per class, empty where absent.
  REQUIRE(RunMaskfarm("export --db " + dir.Db() + " --out " + (dir.root / "npy").string() +
                      " --format npy --classes person,dynamic").exit_code == 0);
  const std::string npy = ReadText(dir.root / "npy" / "two-class.npy");
  REQUIRE_THAT(npy, Catch::Contains("'descr': '|i1'") && Catch::Contains("(90, 2)"));
  REQUIRE(static_cast<int8_t>(npy[npy.size() - 1]) == -1);
  REQUIRE(ReadJson(dir.root / "npy" / "two-class.meta.json")["frames"].size() == 90);
  REQUIRE(RunMaskfarm("export --db " + dir.Db() + " --out " + (dir.root / "csv").string() +
                      " --format csv --classes person,dynamic").exit_code == 0);
  std::istringstream csv(ReadText(dir.root / "csv" / "two-class.csv"));
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  REQUIRE(header == "row,list_line,stamp,rgb,depth,label.person,present.person,mask_file.person,"
                    "label.dynamic,present.dynamic,mask_file.dynamic");
  REQUIRE(first.substr(first.size() - 4) == ",,0,");  // dynamic: no label, not present, no file
}

TEST_CASE("export refuses, writing nothing: no labelled sequence, a dataset root that is not there", "[export]") {
  const FarmDir dir("export-refused", {"late-mover"}, kSmallConfig);
  // Recorded, never run: nothing is labelled.
  REQUIRE(RunMaskfarm(dir.Args(dir.Db()) + " --no-runs").exit_code == 0);
  const fs::path out = dir.root / "out";
  const CommandResult none = RunMaskfarm("export --db " + dir.Db() + " --out " + out.string());
  REQUIRE(none.exit_code == 1);
  REQUIRE_THAT(none.out, Catch::Contains("no labelled sequence to export"));
  REQUIRE(!fs::exists(out));

  REQUIRE(RunMaskfarm(dir.Args(dir.Db())).exit_code == 0);
  const CommandResult nowhere =
      RunMaskfarm("export --db " + dir.Db() + " --out " + out.string() + " --dataset-root /nowhere/at/all");
  REQUIRE(nowhere.exit_code == 2);
  REQUIRE_THAT(nowhere.out, Catch::Contains("/nowhere/at/all: no such folder (--dataset-root)"));
  REQUIRE(RunMaskfarm("export --db " + dir.Db() + " --out " + out.string() + " --classes a,a").exit_code == 2);
  REQUIRE(!fs::exists(out));

  // A folder that no longer holds the frames that were annotated: refused, naming it.
  const fs::path moved = dir.root / "copy";
  fs::create_directories(moved);
  fs::copy(SmallSequence("late-mover"), moved / "late-mover", fs::copy_options::recursive);
  std::ofstream(moved / "late-mover" / "rgb.txt", std::ios::app) << "";  // same frames: accepted
  REQUIRE(RunMaskfarm("export --db " + dir.Db() + " --out " + out.string() + " --dataset-root " + moved.string()).exit_code == 0);
  fs::remove_all(out);
  std::string list = ReadText(moved / "late-mover" / "rgb.txt");
  const size_t last = list.rfind('\n', list.size() - 2);
  std::ofstream(moved / "late-mover" / "rgb.txt") << list.substr(0, last + 1);  // one frame less
  const CommandResult changed =
      RunMaskfarm("export --db " + dir.Db() + " --out " + out.string() + " --dataset-root " + moved.string());
  REQUIRE(changed.exit_code == 1);
  REQUIRE_THAT(changed.out, Catch::Contains("holds 89 frames, 90 were annotated"));
  REQUIRE(!fs::exists(out));
}
