#include "sampler/mask_sampler.h"

#include <boost/math/distributions/chi_squared.hpp>
#include <catch2/catch.hpp>
#include <tbb/task_arena.h>

#include <map>
#include <string>

using namespace maskfarm;

namespace {

std::string ColumnString(const TemporalMask& mask, int cls) {
  const uint8_t* column = mask.Column(cls);
  std::string s;
  for (int f = 0; f < mask.frames; ++f) s += column[f] ? '1' : '0';
  return s;
}

// Every member of E(l, k0, k1), by brute force.
std::vector<std::string> EnumerateSpace(int l, int k0, int k1) {
  std::vector<std::string> members;
  for (uint32_t s = 0; s < (1u << l); ++s) {
    TemporalMask mask(l, 1);
    for (int f = 0; f < l; ++f) mask.Set(f, 0, (s >> f) & 1);
    if (ColumnRespectsRuns(mask, 0, k0, k1)) members.push_back(ColumnString(mask, 0));
  }
  return members;
}

// Pearson's statistic over `cells` equally likely outcomes against the critical value at which a
// correct sampler is rejected with probability 1e-6.
void RequireUniform(const std::map<std::string, int>& observed, size_t cells, int draws) {
  REQUIRE(observed.size() <= cells);
  const double expected = static_cast<double>(draws) / static_cast<double>(cells);
  double statistic = (static_cast<double>(cells) - static_cast<double>(observed.size())) * expected;
  for (const auto& [key, n] : observed) statistic += (n - expected) * (n - expected) / expected;
  const boost::math::chi_squared distribution(static_cast<double>(cells - 1));
  const double critical = boost::math::quantile(boost::math::complement(distribution, 1e-6));
  INFO("chi2=" << statistic << " critical(1e-6)=" << critical << " cells=" << cells);
  REQUIRE(statistic < critical);
}

}  // namespace

TEST_CASE("the paper's examples are classified as the paper says", "[sampler]") {
  auto parse = [](const std::string& s) { return ParseMaskLine("[\"" + s + "\"]"); };
  REQUIRE(ColumnRespectsRuns(parse("1110000"), 0, 2, 3));
  REQUIRE(ColumnRespectsRuns(parse("0011100"), 0, 2, 3));
  REQUIRE_FALSE(ColumnRespectsRuns(parse("1110111"), 0, 2, 3));
  REQUIRE_FALSE(ColumnRespectsRuns(parse("0011000"), 0, 2, 3));
}

TEST_CASE("every sample lies in E", "[sampler]") {
  for (auto [l, k0, k1] : std::vector<std::array<int, 3>>{
           {7, 2, 3}, {50, 1, 1}, {300, 25, 25}, {1000, 3, 60}, {5000, 25, 25}, {26, 25, 25}}) {
    SamplerOptions options;
    options.space = {l, k0, k1};
    options.classes = 3;
    options.seed = 42;
    const MaskSampler sampler(options);
    for (const TemporalMask& mask : sampler.SampleRange("seq", 0, 40)) {
      REQUIRE(mask.frames == l);
      for (int c = 0; c < 3; ++c) {
        INFO("l=" << l << " k0=" << k0 << " k1=" << k1 << " mask=" << ColumnString(mask, c));
        REQUIRE(ColumnRespectsRuns(mask, c, k0, k1));
      }
    }
  }
}

TEST_CASE("samples are uniform over E (chi-square, rejection probability 1e-6)", "[sampler]") {
  for (auto [l, k0, k1] : std::vector<std::array<int, 3>>{{7, 2, 3}, {8, 1, 1}, {12, 2, 3},
                                                          {14, 3, 2}, {16, 4, 4}}) {
    const std::vector<std::string> members = EnumerateSpace(l, k0, k1);
    SamplerOptions options;
    options.space = {l, k0, k1};
    options.seed = 7;
    const MaskSampler sampler(options);
    REQUIRE(sampler.Space().Count() == members.size());
    const int draws = static_cast<int>(members.size()) * 60;
    std::map<std::string, int> observed;
    for (const TemporalMask& mask : sampler.SampleRange("chi2", 0, static_cast<uint64_t>(draws))) {
      observed[ColumnString(mask, 0)]++;
    }
    for (const auto& [key, n] : observed) {
      REQUIRE(std::find(members.begin(), members.end(), key) != members.end());
    }
    INFO("l=" << l << " k0=" << k0 << " k1=" << k1);
    RequireUniform(observed, members.size(), draws);
  }
}

TEST_CASE("multi-class masks are uniform over E^p", "[sampler]") {
  SamplerOptions options;
  options.space = {7, 2, 3};
  options.classes = 2;
  options.seed = 11;
  const MaskSampler sampler(options);
  const int cells = 9 * 9;
  const int draws = cells * 80;
  std::map<std::string, int> observed;
  for (const TemporalMask& mask : sampler.SampleRange("pairs", 0, draws)) {
    observed[FormatMaskLine(mask)]++;
  }
  RequireUniform(observed, cells, draws);
}

TEST_CASE("sampling is reproducible across runs and thread counts", "[sampler]") {
  SamplerOptions options;
  options.space = {2000, 25, 25};
  options.classes = 4;
  options.seed = 2024;
  const MaskSampler first(options);
  const MaskSampler second(options);
  std::vector<TemporalMask> one_thread, two_threads;
  tbb::task_arena(1).execute([&] { one_thread = first.SampleRange("walking_xyz", 5, 64); });
  tbb::task_arena(2).execute([&] { two_threads = second.SampleRange("walking_xyz", 5, 64); });
  REQUIRE(one_thread == two_threads);
  for (uint64_t i = 0; i < 64; ++i) REQUIRE(first.Sample("walking_xyz", 5 + i) == one_thread[i]);

  // Another seed or sequence name gives other masks.
  options.seed = 2025;
  REQUIRE_FALSE(MaskSampler(options).Sample("walking_xyz", 5) == one_thread[0]);
  REQUIRE_FALSE(first.Sample("walking_static", 5) == one_thread[0]);
}

TEST_CASE("the random stream is fixed by its key, independent of the platform", "[sampler]") {
  // These values pin the portable generator (SplitMix64 keyed by FNV-1a): a change here means
  // masks drawn by an earlier maskfarm, or on another machine, would no longer be reproduced.
  REQUIRE(StableHash("") == 0xcbf29ce484222325ULL);
  REQUIRE(StableHash("a") == 0xaf63dc4c8601ec8cULL);
  Rng rng(0);
  REQUIRE(rng.Next() == 0xe220a8397b1dcdafULL);  // SplitMix64's published first output for 0
  Rng bounded(StreamKey(1, "x", 2, 3));
  for (int i = 0; i < 1000; ++i) REQUIRE(bounded.UniformBelow(uint64_t{7}) < 7);
}

TEST_CASE("the mask line format round-trips and rejects malformed lines", "[sampler]") {
  TemporalMask mask(5, 2);
  mask.Set(1, 0, 1);
  mask.Set(4, 1, 1);
  REQUIRE(FormatMaskLine(mask) == "[\"01000\",\"00001\"]");
  REQUIRE(ParseMaskLine(FormatMaskLine(mask)) == mask);
  REQUIRE_THROWS_WITH(ParseMaskLine("0101"), Catch::Contains("JSON"));
  REQUIRE_THROWS_WITH(ParseMaskLine("[\"01\",\"011\"]"), Catch::Contains("has 3 frames"));
  REQUIRE_THROWS_WITH(ParseMaskLine("[\"0120\"]"), Catch::Contains("'2'"));
}
