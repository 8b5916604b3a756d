// bench/proxy_fidelity on scores files in which ORB-SLAM2 did not run: a sequence whose runs are
// mostly not `ok` is left out, saying so, as the farm's max_failure_rate stops one; with nothing
// left it exits 1. Its crashed runs score 0, and zeros would otherwise rank as scores. A file of a
// few masks, without the baselines, is compared too, and a sequence of a single mask has no rho.
// --against runs no orbvo, so these need no rendering.
#include "run_command.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// One line of a scores file: the mask's runs, each ok with `usm` or crashed (0, no ATE).
std::string ScoresLine(const std::string& sequence, const std::string& name, const std::string& mask,
                       const std::vector<double>& usms, int crashed) {
  nlohmann::json runs = nlohmann::json::array();
  for (size_t i = 0; i < usms.size(); ++i) {
    const bool ok = static_cast<int>(i) >= crashed;
    runs.push_back({{"usm", ok ? usms[i] : 0.0},
                    {"tracking_rate", ok ? 1.0 : 0.0},
                    {"ate_rmse", ok ? nlohmann::json(0.01) : nlohmann::json()},
                    {"status", ok ? "ok" : "crashed"}});
  }
  return nlohmann::json{{"sequence", sequence}, {"mask_name", name}, {"mask", mask}, {"runs", runs}}.dump() + "\n";
}

// A sequence's masks in both files, scored in rising order: the reference's three runs alike,
// `against`'s second a little higher and its first `crashed` crashed.
void WriteSequence(std::ofstream& reference, std::ofstream& against, const std::string& sequence,
                   const std::vector<std::string>& names, const std::vector<std::string>& masks, int crashed) {
  for (size_t m = 0; m < masks.size(); ++m) {
    const double usm = 0.1 + 0.15 * static_cast<double>(m);
    reference << ScoresLine(sequence, names[m], masks[m], {usm, usm, usm}, 0);
    against << ScoresLine(sequence, names[m], masks[m], {usm, usm + 0.01, usm}, crashed);
  }
}

// `dir`, emptied or made.
fs::path EmptyDir(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Five masks (named as the benchmark's) of each of two sequences; in `against`, `crashed_a` and
// `crashed_b` of each mask's three runs of the first and the second sequence crashed.
void WriteFiles(const fs::path& dir, int crashed_a, int crashed_b) {
  EmptyDir(dir);
  std::ofstream reference(dir / "reference.jsonl"), against(dir / "against.jsonl");
  const std::vector<std::string> names = {"never", "always", "oracle", "s0", "s1"};
  const std::vector<std::string> masks = {"0000", "1111", "0011", "1100", "0110"};
  WriteSequence(reference, against, "inversion-901", names, masks, crashed_a);
  WriteSequence(reference, against, "late-mover-902", names, masks, crashed_b);
}

CommandResult ProxyFidelity(const fs::path& dir) {
  return RunCommand(std::string(MASKFARM_PROXY_FIDELITY) + " --against " + (dir / "against.jsonl").string() + " " +
                    MASKFARM_BINARY + " " + (dir / "reference.jsonl").string());
}

}  // namespace

TEST_CASE("proxy_fidelity leaves out a sequence whose runs mostly crashed, and with none left exits 1") {
  const fs::path dir = fs::temp_directory_path() / "maskfarm_proxy_fidelity_test";

  SECTION("one run in three crashed: ranked, the crash scored 0") {
    WriteFiles(dir, 0, 1);
    const CommandResult result = ProxyFidelity(dir);
    INFO(result.out);
    CHECK(result.exit_code == 0);
    CHECK(result.out.find("left out") == std::string::npos);
    CHECK(result.out.find("late-mover-902       rho 1.000") != std::string::npos);
  }
  SECTION("two in three crashed in one sequence: it is left out, the other ranked") {
    WriteFiles(dir, 0, 2);
    const CommandResult result = ProxyFidelity(dir);
    INFO(result.out);
    CHECK(result.exit_code == 0);
    CHECK(result.out.find("late-mover-902       left out: " + (dir / "against.jsonl").string() +
                          " has 10 of its 15 runs not ok") != std::string::npos);
    CHECK(result.out.find("late-mover-902       rho") == std::string::npos);
    CHECK(result.out.find("inversion-901        rho 1.000") != std::string::npos);
  }
  SECTION("every sequence mostly crashed: nothing to compare") {
    WriteFiles(dir, 3, 2);
    const CommandResult result = ProxyFidelity(dir);
    INFO(result.out);
    CHECK(result.exit_code == 1);
    CHECK(result.out.find("inversion-901        left out") != std::string::npos);
    CHECK(result.out.find("no sequence to compare") != std::string::npos);
  }
  fs::remove_all(dir);
}

TEST_CASE("proxy_fidelity compares a few masks without never, always and oracle, and gives one mask no rho") {
  const fs::path dir = EmptyDir(fs::temp_directory_path() / "maskfarm_proxy_fidelity_few_masks_test");
  std::ofstream reference(dir / "reference.jsonl"), against(dir / "against.jsonl");
  WriteSequence(reference, against, "late-mover-near-903", {"s0", "s1", "s2"}, {"1100", "0110", "0011"}, 0);

  SECTION("the baselines missing are marked") {
    reference.close(), against.close();
    const CommandResult result = ProxyFidelity(dir);
    INFO(result.out);
    CHECK(result.exit_code == 0);
    CHECK(result.out.find("late-mover-near-903  rho 1.000") != std::string::npos);
    CHECK(result.out.find("never -, always -, oracle -") != std::string::npos);
  }
  SECTION("a sequence of one mask has no rho and stays out of the median") {
    WriteSequence(reference, against, "static-start-904", {"s0"}, {"1100"}, 0);
    reference.close(), against.close();
    const CommandResult result = ProxyFidelity(dir);
    INFO(result.out);
    CHECK(result.exit_code == 0);
    CHECK(result.out.find("static-start-904     rho -, regret 0.000") != std::string::npos);
    // 0 for the one-mask sequence would have made the median 0.500.
    CHECK(result.out.find("proxy_fidelity: median rho 1.000 (target") != std::string::npos);
  }
  fs::remove_all(dir);
}
