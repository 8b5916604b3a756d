// The order in which a stage's runs go to the workers (annotator/run_order.h).
#include "annotator/run_order.h"

#include <catch2/catch.hpp>

#include <set>

using namespace maskfarm;

namespace {

std::shared_ptr<const TemporalMask> Mask(const std::string& column) {
  TemporalMask mask(static_cast<int>(column.size()), 1);
  for (size_t f = 0; f < column.size(); ++f) mask.Set(static_cast<int>(f), 0, column[f] == '1');
  return std::make_shared<const TemporalMask>(mask);
}

}  // namespace

TEST_CASE("run lanes: one lane per worker by seed, each sorted by seed then mask frame by frame", "[workers]") {
  const auto a = Mask("0011"), b = Mask("0001"), c = Mask("1000"), d = Mask("0010");
  std::vector<PlannedRun> runs;
  for (const auto& mask : {a, b, c, d}) {
    for (uint64_t seed : {7, 3, 5}) runs.push_back({RunKind::kSample, "s", 0, seed, mask});
  }
  const auto lanes = RunLanes(runs, 2);
  REQUIRE(lanes.size() == 2);
  // Seeds 3, 5, 7 in turn: 3 and 7 to lane 0, 5 to lane 1.
  std::vector<std::pair<uint64_t, std::string>> lane0, lane1;
  auto column = [&](size_t i) {
    std::string text;
    for (int f = 0; f < runs[i].mask->frames; ++f) text += runs[i].mask->At(f, 0) ? '1' : '0';
    return text;
  };
  for (size_t i : lanes[0]) lane0.emplace_back(runs[i].seed, column(i));
  for (size_t i : lanes[1]) lane1.emplace_back(runs[i].seed, column(i));
  const std::vector<std::pair<uint64_t, std::string>> expect0 = {
      {3, "0001"}, {3, "0010"}, {3, "0011"}, {3, "1000"}, {7, "0001"}, {7, "0010"}, {7, "0011"}, {7, "1000"}};
  const std::vector<std::pair<uint64_t, std::string>> expect1 = {{5, "0001"}, {5, "0010"}, {5, "0011"}, {5, "1000"}};
  REQUIRE(lane0 == expect0);
  REQUIRE(lane1 == expect1);
  // One worker: everything in one lane, every run once.
  const auto one = RunLanes(runs, 1);
  REQUIRE(one.size() == 1);
  REQUIRE(std::set<size_t>(one[0].begin(), one[0].end()).size() == runs.size());
}

TEST_CASE("run lanes: a lane that runs dry takes the back half of the longest", "[workers]") {
  std::vector<std::deque<size_t>> lanes = {{}, {1, 2, 3, 4, 5}, {6, 7}};
  REQUIRE(StealHalf(lanes, 0));
  REQUIRE(lanes[0] == std::deque<size_t>{3, 4, 5});
  REQUIRE(lanes[1] == std::deque<size_t>{1, 2});
  std::vector<std::deque<size_t>> dry = {{}, {1}, {}};
  REQUIRE(!StealHalf(dry, 0));
  REQUIRE(dry[1] == std::deque<size_t>{1});
}
