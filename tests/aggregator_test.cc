#include "aggregator/candidates.h"
#include "aggregator/normalized_r.h"
#include "aggregator/r_matrix.h"
#include "aggregator/selection.h"
#include "core/temporal_mask.h"

#include <catch2/catch.hpp>
#include <tbb/task_arena.h>

#include <random>

using namespace maskfarm;

namespace {

std::vector<TemporalMask> RandomMasks(std::mt19937_64& rng, int q, int frames, int classes) {
  std::vector<TemporalMask> masks;
  std::bernoulli_distribution bit(0.4);
  for (int z = 0; z < q; ++z) {
    TemporalMask m(frames, classes);
    for (int f = 0; f < frames; ++f)
      for (int c = 0; c < classes; ++c) m.Set(f, c, bit(rng));
    masks.push_back(m);
  }
  return masks;
}

}  // namespace

TEST_CASE("fast R equals the naive double sum on random inputs", "[aggregator]") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> score(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int q = 5 + trial * 3;
    const auto masks = RandomMasks(rng, q, 40 + trial, 1 + trial % 4);
    std::vector<double> scores;
    for (int z = 0; z < q; ++z) scores.push_back(score(rng));
    // Ties: a few equal scores, and gates of different strength.
    scores[1] = scores[0];
    NoiseModel noise{0.02 * (trial % 3), 0.05 * (trial % 2)};
    const Eigen::MatrixXd fast = ComputeR(masks, scores, noise);
    const Eigen::MatrixXd naive = ComputeRNaive(masks, scores, noise);
    INFO("trial " << trial);
    REQUIRE(naive.norm() > 0);
    REQUIRE((fast - naive).norm() / naive.norm() < 1e-12);
  }
}

TEST_CASE("R points to the frames whose masking raised the score", "[aggregator]") {
  // Masking frames 2-3 helps, masking frames 6-7 hurts; the gate ignores tiny differences.
  std::vector<TemporalMask> masks;
  std::vector<double> scores;
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      TemporalMask m(8, 1);
      m.Set(2, 0, static_cast<uint8_t>(a));
      m.Set(3, 0, static_cast<uint8_t>(a));
      m.Set(6, 0, static_cast<uint8_t>(b));
      m.Set(7, 0, static_cast<uint8_t>(b));
      masks.push_back(m);
      scores.push_back(0.5 + 0.3 * a - 0.2 * b);
    }
  }
  const Eigen::MatrixXd r = ComputeR(masks, scores, NoiseModel{0.01, 0.0});
  REQUIRE(r(2, 0) > 0);
  REQUIRE(r(6, 0) < 0);
  REQUIRE(r(0, 0) == 0);
  REQUIRE(r(2, 0) == Approx(r(3, 0)));
  // A gate wider than every difference leaves no evidence at all.
  REQUIRE(ComputeR(masks, scores, NoiseModel{1.0, 0.0}).isZero());
}

TEST_CASE("fast R is identical for any thread count", "[aggregator]") {
  std::mt19937_64 rng(5);
  const auto masks = RandomMasks(rng, 60, 3000, 3);
  std::vector<double> scores;
  std::uniform_real_distribution<double> score(0.0, 1.0);
  for (size_t z = 0; z < masks.size(); ++z) scores.push_back(score(rng));
  Eigen::MatrixXd one, two;
  tbb::task_arena(1).execute([&] { one = ComputeR(masks, scores, NoiseModel{}); });
  tbb::task_arena(2).execute([&] { two = ComputeR(masks, scores, NoiseModel{}); });
  REQUIRE(one == two);
}

TEST_CASE("R rejects mismatched inputs", "[aggregator]") {
  std::vector<TemporalMask> masks = {TemporalMask(4, 1), TemporalMask(5, 1)};
  REQUIRE_THROWS_WITH(ComputeR(masks, {0.1, 0.2}, NoiseModel{}), Catch::Contains("mask 0 is 4x1"));
  REQUIRE_THROWS_WITH(ComputeR(masks, {0.1}, NoiseModel{}), Catch::Contains("one score per mask"));
}

TEST_CASE("normalisation maps each column to [0, 1] and flags constant columns", "[aggregator]") {
  Eigen::MatrixXd r(4, 2);
  r << -2, 3, 0, 3, 2, 3, 1, 3;
  const NormalizedR n = NormalizeColumns(r);
  REQUIRE(n.informative == std::vector<bool>{true, false});
  REQUIRE(n.values(0, 0) == 0.0);
  REQUIRE(n.values(2, 0) == 1.0);
  REQUIRE(n.values(1, 0) == Approx(0.5));
  REQUIRE(n.values.col(1).isZero());
  REQUIRE(n.values.allFinite());
  REQUIRE(n.column_min[1] == 3.0);
}

TEST_CASE("candidates binarise one class at a time and share equal masks", "[aggregator]") {
  Eigen::MatrixXd r(5, 2);
  r << 0.0, 7, 0.5, 7, 1.0, 7, 0.25, 7, 0.75, 7;
  const NormalizedR n = NormalizeColumns(r);
  const auto candidates = BuildCandidates(n, {0.0, 0.3, 0.4, 0.6, 0.9});
  // Class 0: never, always (= t 0.0), then 0.3 and 0.4 give the same column {0,1,1,0,1}; 0.6
  // gives {0,0,1,0,1}; 0.9 {0,0,1,0,0}. Class 1 has a constant R: only never / always.
  REQUIRE(candidates.size() == 7);
  REQUIRE(candidates[0].fallback);
  REQUIRE(candidates[0].masked_frames == 0);
  REQUIRE(candidates[1].masked_frames == 5);
  REQUIRE(candidates[1].thresholds == std::vector<double>{0.0});
  REQUIRE(candidates[2].thresholds == std::vector<double>{0.3, 0.4});
  REQUIRE(candidates[2].column == std::vector<uint8_t>{0, 1, 1, 0, 1});
  REQUIRE(candidates[2].masked_frames == 3);
  REQUIRE_FALSE(candidates[2].fallback);
  REQUIRE(candidates[3].column == std::vector<uint8_t>{0, 0, 1, 0, 1});
  REQUIRE(candidates[4].column == std::vector<uint8_t>{0, 0, 1, 0, 0});
  REQUIRE(candidates[5].class_index == 1);
  REQUIRE(candidates[5].fallback);
  REQUIRE(candidates[5].masked_frames == 0);
  REQUIRE(candidates[6].masked_frames == 5);
}

TEST_CASE("selection: best score, and among equivalents the most masked frames", "[aggregator]") {
  const NoiseModel noise{0.01, 0.0};
  REQUIRE(SelectCandidate({0.5, 0.8, 0.7}, {1, 2, 3}, noise) == 1);
  // 0.795 is within 0.01 of 0.8 and masks more frames.
  REQUIRE(SelectCandidate({0.5, 0.8, 0.795}, {1, 2, 3}, noise) == 2);
  // Relative noise: 5 % of 0.8 = 0.04 covers 0.77.
  REQUIRE(SelectCandidate({0.77, 0.8}, {9, 2}, NoiseModel{0.0, 0.05}) == 0);
  // Exact ties in both keys: the lower index.
  REQUIRE(SelectCandidate({0.8, 0.8}, {4, 4}, noise) == 0);
  REQUIRE_THROWS(SelectCandidate({}, {}, noise));
}

TEST_CASE("the label concatenates the per-class winners", "[aggregator]") {
  Eigen::MatrixXd r(4, 2);
  r << 0.0, 1.0, 1.0, 0.0, 0.2, 0.7, 0.8, 0.1;
  const NormalizedR n = NormalizeColumns(r);
  const auto candidates = BuildCandidates(n, {0.5, 0.85});
  // class 0: never, always, {0,1,0,1}, {0,1,0,0}; class 1: never, always, {1,0,1,0}, {1,0,0,0}
  REQUIRE(candidates.size() == 8);
  std::vector<double> scores = {0.3, 0.2, 0.6, 0.9, 0.1, 0.2, 0.7, 0.4};
  const auto winners = SelectPerClass(candidates, scores, NoiseModel{0.01, 0.0});
  REQUIRE(winners.size() == 2);
  REQUIRE(winners[0].candidate == 3);
  REQUIRE(winners[1].candidate == 6);
  const TemporalMask label = ConcatenateLabel(candidates, winners, 4, 2);
  TemporalMask expected(4, 2);
  for (int f = 0; f < 4; ++f) {
    expected.Set(f, 0, candidates[3].column[static_cast<size_t>(f)]);
    expected.Set(f, 1, candidates[6].column[static_cast<size_t>(f)]);
  }
  REQUIRE(label == expected);
}

TEST_CASE("aggregation options are checked", "[aggregator]") {
  AggregationOptions options;
  REQUIRE(options.thresholds.size() == 19);
  REQUIRE(options.thresholds.front() == Approx(0.05));
  REQUIRE(options.thresholds.back() == Approx(0.95));
  REQUIRE_NOTHROW(options.Check());
  options.thresholds = {0.5, 1.5};
  REQUIRE_THROWS_WITH(options.Check(), Catch::Contains("[0, 1]"));
  options.thresholds = {};
  REQUIRE_THROWS(options.Check());
  options = AggregationOptions{};
  options.noise.sigma_a = -1;
  REQUIRE_THROWS_WITH(options.Check(), Catch::Contains("sigma_a"));
}

TEST_CASE("candidates projected onto E(l, k0, k1) respect the minimum runs", "[aggregator]") {
  std::vector<uint8_t> column = {0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0};
  ProjectOntoRuns(column, 2, 3);
  // The 1-gap of one 0 is filled, the lone 1 at 14 is dropped.
  REQUIRE(column == std::vector<uint8_t>{0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0});
  std::mt19937_64 rng(1);
  std::bernoulli_distribution bit(0.5);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> c(60);
    for (auto& b : c) b = bit(rng);
    ProjectOntoRuns(c, 4, 6);
    maskfarm::TemporalMask mask(60, 1);
    for (int f = 0; f < 60; ++f) mask.Set(f, 0, c[static_cast<size_t>(f)]);
    REQUIRE(maskfarm::ColumnRespectsRuns(mask, 0, 4, 6));
  }
  Eigen::MatrixXd r(10, 1);
  r << 0, 0.9, 0.1, 0.95, 1, 0.9, 0.2, 0.1, 0, 0.1;
  const auto candidates = BuildCandidates(NormalizeColumns(r), {0.5}, {2, 3});
  // [R >= 0.5] = 0 1 0 1 1 1 0 0 0 0: both short 0-runs (the first run counts too) become 1s.
  REQUIRE(candidates.back().column == std::vector<uint8_t>{1, 1, 1, 1, 1, 1, 0, 0, 0, 0});
}
