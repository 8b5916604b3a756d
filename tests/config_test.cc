// The farm config read strictly: integers within their ranges (none wraps), no fraction for an
// integer, one JSON value with no key twice, and a bound on the runs a config plans.
#include "annotator/farm_config.h"
#include "annotator/sequence_noise.h"
#include "orbvo/options.h"

#include <cmath>

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

using namespace maskfarm;
namespace fs = std::filesystem;

namespace {

// The config file `text` read as `maskfarm annotate --config` reads it; the error's text, or "".
std::string ErrorOf(const std::string& text) {
  const fs::path path = fs::temp_directory_path() / "maskfarm_config_test.json";
  std::ofstream(path) << text;
  try {
    FarmConfig::FromFile(path.string());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

FarmConfig Read(const std::string& text) {
  const fs::path path = fs::temp_directory_path() / "maskfarm_config_test.json";
  std::ofstream(path) << text;
  return FarmConfig::FromFile(path.string());
}

}  // namespace

TEST_CASE("config: integers are read within their ranges, never wrapped or rounded", "[config]") {
  CHECK_THAT(ErrorOf(R"({"samples": 4294967298})"), Catch::Contains("'samples' is 4294967298, more than 2147483647"));
  CHECK_THAT(ErrorOf(R"({"samples": 2147483648})"), Catch::Contains("'samples' is 2147483648, more than 2147483647"));
  CHECK_THAT(ErrorOf(R"({"k0": 4294967306})"), Catch::Contains("'k0' is 4294967306"));
  CHECK_THAT(ErrorOf(R"({"runs": 1e9})"), Catch::Contains("runs must be at most 1000"));
  CHECK_THAT(ErrorOf(R"({"samples": 8.5})"), Catch::Contains("'samples' must be a whole number, got 8.5"));
  CHECK_THAT(ErrorOf(R"({"seed": -1})"), Catch::Contains("'seed' is -1, outside 0.."));
  CHECK_THAT(ErrorOf(R"({"seed": 0.5})"), Catch::Contains("'seed' must be a whole number"));
  CHECK_THAT(ErrorOf(R"({"runs": "3"})"), Catch::Contains("'runs' has the wrong type"));
  CHECK_THAT(ErrorOf(R"({"backend": {"command": "slam", "mask_margin": -3}})"),
             Catch::Contains("backend.mask_margin must be in 0..1000"));
  CHECK_THAT(ErrorOf(R"({"features": 1000000})"), Catch::Contains("features must be in 50..100000"));
  // Whole numbers written as JSON may write them, and the full range of seeds.
  CHECK(Read(R"({"samples": 8.0, "runs": 2})").samples == 8);
  CHECK(Read(R"({"seed": 18446744073709551615})").seed == 18446744073709551615ULL);
  CHECK(Read(R"({"seed": 9223372036854775807})").seed == 9223372036854775807ULL);
}

TEST_CASE("config: strict JSON, one value and no key twice", "[config]") {
  CHECK_THAT(ErrorOf(R"({"samples": 8} {"samples": 9})"), Catch::Contains("not valid JSON"));
  CHECK_THAT(ErrorOf(R"({"samples": 8} trailing)"), Catch::Contains("not valid JSON"));
  CHECK_THAT(ErrorOf(R"({"samples": 8, "runs": 2, "samples": 9})"), Catch::Contains("the key 'samples' appears twice"));
  CHECK_THAT(ErrorOf(R"({"backend": {"command": "a", "command": "b"}})"),
             Catch::Contains("the key 'command' appears twice"));
  // The same key in two objects is no duplicate.
  CHECK(ErrorOf(R"({"backend": {"type": "command", "command": "slam"}, "mode": "rgbd"})").empty());
}

TEST_CASE("config: a config that plans too many runs is refused with the count, unless confirmed", "[config]") {
  const std::string error = ErrorOf(R"({"samples": 100000, "runs": 100})");
  CHECK_THAT(error, Catch::Contains("this config plans at least 20"));
  CHECK_THAT(error, Catch::Contains("more than max_planned_runs 1000000"));
  const FarmConfig confirmed = Read(R"({"samples": 100000, "runs": 100, "max_planned_runs": 30000000})");
  CHECK(confirmed.PlannedRunsAtLeast() > 1000000);
  // The bound changes no result, so it is not part of the config's identity.
  CHECK(Read(R"({"samples": 10, "runs": 2, "max_planned_runs": 5000})").Hash() ==
        Read(R"({"samples": 10, "runs": 2})").Hash());
  CHECK(Read(R"({"samples": 10, "runs": 2})").Hash() != Read(R"({"samples": 10, "runs": 3})").Hash());
}

TEST_CASE("noise: orbvo keeps the fixed sigma_a, an external SLAM's is measured from the sample runs", "[config]") {
  const FarmConfig orbvo = Read("{}");
  CHECK(orbvo.Noise() == "fixed");
  CHECK_FALSE(orbvo.ToJson().contains("noise"));  // orbvo's configs and hashes stay as they were
  const FarmConfig server = Read(R"({"backend": {"type": "server", "command": "slam"}})");
  CHECK(server.Noise() == "runs");
  CHECK(server.ToJson()["noise"] == "runs");
  CHECK(Read(R"({"backend": {"type": "server", "command": "slam"}, "noise": "fixed"})").Noise() == "fixed");
  CHECK(server.Hash() != Read(R"({"backend": {"type": "server", "command": "slam"}, "noise": "fixed"})").Hash());
  CHECK_THAT(ErrorOf(R"({"noise": "measured"})"), Catch::Contains("noise must be \"fixed\" or \"runs\""));

  // Three samples of 4 runs, their standard deviations 0, 0.0115 and 0.0231.
  SequenceState state;
  const std::vector<std::vector<double>> scores = {
      {0.5, 0.5, 0.5, 0.5}, {0.49, 0.51, 0.49, 0.51}, {0.48, 0.52, 0.48, 0.52}};
  for (size_t s = 0; s < scores.size(); ++s) {
    for (size_t r = 0; r < scores[s].size(); ++r) {
      RunRecord run;
      run.kind = RunKind::kSample;
      run.item = std::to_string(s);
      run.repetition = static_cast<int>(r);
      run.score = scores[s][r];
      state.runs.push_back(run);
    }
  }
  RunRecord baseline = state.runs.front();  // other kinds do not count
  baseline.kind = RunKind::kBaseline;
  baseline.score = 0.9;
  state.runs.push_back(baseline);
  const MeasuredNoise measured = MeasureNoise(state.runs, 4);
  CHECK(measured.samples == 3);
  CHECK(measured.run_spread == Approx(std::sqrt(4 * 0.01 * 0.01 / 3)));  // the median: the middle sample's
  CHECK(measured.sigma_a == Approx(2 * std::sqrt(2.0) * 1.2533 * measured.run_spread / 2));

  FarmConfig runs = server;
  runs.runs = 4;
  CHECK(SequenceNoise(runs, state).sigma_a == Approx(measured.sigma_a));
  runs.sigma_a = 0.5;  // the config's sigma_a is the floor
  CHECK(SequenceNoise(runs, state).sigma_a == 0.5);
  FarmConfig fixed = orbvo;
  fixed.runs = 4;
  CHECK(SequenceNoise(fixed, state).sigma_a == 0.005);
  CHECK(SequenceNoise(runs, SequenceState{}).sigma_a == 0.5);  // no sample run yet: the config's
}

TEST_CASE("config: the extractor is pool unless set, in the hash when set, refused when unknown",
          "[config]") {
  const FarmConfig pool = Read("{}");
  CHECK(pool.extractor == "pool");
  CHECK_FALSE(pool.ToJson().contains("extractor"));  // older configs and hashes stay as they were
  CHECK(Read(R"({"extractor": "pool"})").Hash() == pool.Hash());
  const FarmConfig orbslam2 = Read(R"({"extractor": "orbslam2"})");
  CHECK(orbslam2.ToJson()["extractor"] == "orbslam2");
  CHECK(orbslam2.Hash() != pool.Hash());
  CHECK_THAT(ErrorOf(R"({"extractor": "sift"})"),
             Catch::Contains("unknown extractor 'sift' (pool or orbslam2)"));
}

// orbvo's runs change with its code: a database made before its results last changed must not
// resume with the runs of today's orbvo (farm_test: "a database from another orbvo results
// version ..."). An external SLAM's runs do not depend on orbvo's code.
TEST_CASE("config: the orbvo backend's hash carries orbvo's results version, an external backend's does not",
          "[config]") {
  const FarmConfig orbvo = Read("{}");
  CHECK(orbvo.Hash() == orbvo.Hash(kOrbvoResultsVersion));
  CHECK(orbvo.Hash(kOrbvoResultsVersion - 1) != orbvo.Hash());
  const FarmConfig command =
      Read(R"({"backend": {"type": "command", "command": "slam {sequence} {output}"}})");
  CHECK(command.Hash(kOrbvoResultsVersion - 1) == command.Hash());
}
