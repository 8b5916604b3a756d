// Runs the maskfarm executable as a user would and checks its output and exit codes.
#include "run_command.h"
#include "core/temporal_mask.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <cstdio>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace {

using Result = CommandResult;
CommandResult Run(const std::string& arguments) { return RunMaskfarm(arguments); }

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

}  // namespace

TEST_CASE("maskfarm --help, --version and command help", "[cli]") {
  const Result help = Run("--help");
  REQUIRE(help.exit_code == 0);
  REQUIRE_THAT(help.out, Catch::Contains("usage: maskfarm <command>"));
  REQUIRE_THAT(help.out, Catch::Contains("count"));
  REQUIRE(Run("--version").out.rfind("maskfarm ", 0) == 0);
  const Result count_help = Run("count --help");
  REQUIRE(count_help.exit_code == 0);
  REQUIRE_THAT(count_help.out, Catch::Contains("--k0"));
}

TEST_CASE("unknown commands and bad options: one-line error, usage, exit 2", "[cli]") {
  const Result unknown = Run("frobnicate");
  REQUIRE(unknown.exit_code == 2);
  REQUIRE(FirstLine(unknown.out) == "maskfarm: error: unknown command 'frobnicate'");
  REQUIRE_THAT(unknown.out, Catch::Contains("usage:"));
  const Result bad = Run("count --length 7 --k0 2 --k1 3 --bogus");
  REQUIRE(bad.exit_code == 2);
  REQUIRE_THAT(FirstLine(bad.out), Catch::StartsWith("maskfarm count: error:"));
  REQUIRE_THAT(FirstLine(bad.out), Catch::Contains("bogus"));
  const Result missing = Run("count --length 7 --k0 2");
  REQUIRE(missing.exit_code == 2);
  REQUIRE_THAT(FirstLine(missing.out), Catch::Contains("k1"));
  REQUIRE(Run("count --length seven --k0 2 --k1 3").exit_code == 2);
  REQUIRE(Run("").exit_code == 2);
}

TEST_CASE("maskfarm help CMD, and every usage error exits 2", "[cli]") {
  const Result help = Run("help check");
  REQUIRE(help.exit_code == 0);
  REQUIRE_THAT(help.out, Catch::Contains("check options") && Catch::Contains("--min-gt-coverage"));
  REQUIRE(Run("help frobnicate").exit_code == 2);
  const std::string data = std::string(MASKFARM_TEST_DATA_DIR) + "/small";
  const std::string db = (std::filesystem::temp_directory_path() / "maskfarm_cli_usage.sqlite").string();
  for (const std::string& wrong :
       {"annotate " + data + " --db " + db + " --jobs -1", "annotate " + data + " --db " + db + " --from " + db + " --shard 4/4",
        "export --db " + db + " --out /tmp/x --format parquet", "slam --sequence " + data + "/late-mover --out /tmp/x --mode lidar",
        "annotate " + data + " --db " + db + " --sequences nothere", "annotate " + data + " --db " + db + " --redo ,",
        "annotate " + data + " --db " + db + " --min-gt-coverage 2", "check " + data + " --min-gt-coverage -1"}) {
    const Result r = Run(wrong);
    INFO(wrong << "\n" << r.out);
    REQUIRE(r.exit_code == 2);
  }
  REQUIRE_FALSE(std::filesystem::exists(db));  // nothing was started
}

TEST_CASE("maskfarm count prints |E| as one decimal line", "[cli]") {
  const Result r = Run("count --length 7 --k0 2 --k1 3");
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.out == "9\n");
  const Result big = Run("count --length 300 --k0 1 --k1 1");
  REQUIRE(big.out ==
          "2037035976334486086268445688409378161051468393665936250636140449354381299763336706183"
          "397376\n");
}

TEST_CASE("maskfarm count and sample: empty spaces and bad k are errors, exit 1", "[cli]") {
  const Result r = Run("sample --length 3 --k0 5 --k1 5 --count 1 --seed 1");
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("is empty"));
  REQUIRE(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  REQUIRE(Run("count --length 10 --k0 0 --k1 3").exit_code == 1);
  REQUIRE(Run("count --length 3 --k0 5 --k1 5").out == "0\n");
}

TEST_CASE("maskfarm sample prints Q JSON lines of P strings of length L, all in E", "[cli]") {
  const Result r = Run("sample --length 120 --k0 10 --k1 15 --classes 3 --count 25 --seed 9");
  REQUIRE(r.exit_code == 0);
  std::istringstream lines(r.out);
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    const maskfarm::TemporalMask mask = maskfarm::ParseMaskLine(line);
    REQUIRE(mask.frames == 120);
    REQUIRE(mask.classes == 3);
    for (int c = 0; c < 3; ++c) REQUIRE(maskfarm::ColumnRespectsRuns(mask, c, 10, 15));
    ++count;
  }
  REQUIRE(count == 25);
  // Same seed, same output; another seed, other masks.
  REQUIRE(Run("sample --length 120 --k0 10 --k1 15 --classes 3 --count 25 --seed 9").out == r.out);
  REQUIRE(Run("sample --length 120 --k0 10 --k1 15 --classes 3 --count 25 --seed 10").out != r.out);
}

TEST_CASE("maskfarm eval --json reports ATE, tracking rate and USM", "[cli][evaluation]") {
  const std::string dir = "/tmp/maskfarm_cli_eval";
  std::system(("mkdir -p " + dir).c_str());
  FILE* gt = std::fopen((dir + "/gt.txt").c_str(), "w");
  FILE* est = std::fopen((dir + "/est.txt").c_str(), "w");
  FILE* frames = std::fopen((dir + "/rgb.txt").c_str(), "w");
  for (int i = 0; i < 100; ++i) {
    const double t = 10.0 + 0.05 * i, x = 0.01 * i, y = 0.1 * std::sin(0.1 * i), z = 0.02 * std::cos(0.2 * i);
    std::fprintf(gt, "%.4f %.6f %.6f %.6f 0 0 0 1\n", t, x, y, z);
    std::fprintf(frames, "%.4f rgb/%d.png\n", t + 0.001, i);
    // The estimate tracks 80 of 100 frames, shifted by 1 m (SE(3) alignment removes that).
    if (i < 80) std::fprintf(est, "%.4f %.6f %.6f %.6f 0 0 0 1\n", t + 0.003, x + 1.0, y, z);
  }
  std::fclose(gt);
  std::fclose(est);
  std::fclose(frames);
  const Result r = Run("eval --gt " + dir + "/gt.txt --est " + dir + "/est.txt --frames " + dir +
                       "/rgb.txt --json --plot " + dir + "/top.png");
  REQUIRE(r.exit_code == 0);
  const auto json = nlohmann::json::parse(r.out);
  REQUIRE(json["matched"] == 80);
  REQUIRE(json["tracked"] == 80);
  REQUIRE(json["frames"] == 100);
  REQUIRE(json["tracking_rate"].get<double>() == Approx(0.8));
  REQUIRE(json["ate_rmse"].get<double>() < 1e-9);
  REQUIRE(json["usm"].get<double>() == Approx(0.8));  // ATE ~ 0, so USM ~ TR
  REQUIRE(json["scale"].get<double>() == 1.0);
  REQUIRE(std::ifstream(dir + "/top.png").good());

  // An estimate with no pose at all: TR = 0, USM = 0, ATE null.
  std::fclose(std::fopen((dir + "/none.txt").c_str(), "w"));
  const Result none = Run("eval --gt " + dir + "/gt.txt --est " + dir + "/none.txt --frames " +
                          dir + "/rgb.txt --json");
  REQUIRE(none.exit_code == 0);
  const std::string none_json = none.out.substr(none.out.find('{'));
  const auto empty = nlohmann::json::parse(none_json);
  REQUIRE(empty["ate_rmse"].is_null());
  REQUIRE(empty["matched"] == 0);
  REQUIRE(empty["tracking_rate"].get<double>() == 0.0);
  REQUIRE(empty["usm"].get<double>() == 0.0);

  // A broken ground truth: one line naming the file, exit 1.
  const Result bad = Run("eval --gt " + dir + "/none.txt --est " + dir + "/est.txt");
  REQUIRE(bad.exit_code == 1);
  REQUIRE_THAT(bad.out, Catch::Contains("none.txt: no data lines"));
  // An unknown option value is a usage error.
  REQUIRE(Run("eval --gt " + dir + "/gt.txt --est " + dir + "/est.txt --align affine").exit_code == 2);
}

TEST_CASE("without its image codecs plugin maskfarm still starts, and image work fails naming it", "[cli]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "maskfarm_cli_no_codecs";
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  fs::copy_file(MASKFARM_BINARY, dir / "bin" / "maskfarm");
  const auto run = [&](const std::string& arguments) {
    return RunCommand("exec " + (dir / "bin" / "maskfarm").string() + " " + arguments);
  };
  REQUIRE(run("count --length 10 --k0 2 --k1 2").exit_code == 0);
  const CommandResult synth = run("synth --scenario inversion --seed 1 --frames 60 --out " + (dir / "seq").string());
  CHECK(synth.exit_code == 1);
  CHECK_THAT(synth.out, Catch::Contains("cannot load the image codecs plugin") &&
                            Catch::Contains((dir / "bin" / "libmaskfarm_imgcodecs.so").string()));
  CHECK(std::count(synth.out.begin(), synth.out.end(), '\n') == 1);
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);  // bin/ only
  fs::remove_all(dir);
}
