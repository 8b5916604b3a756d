#include "sampler/sample_space.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <climits>
#include <vector>

using maskfarm::BigInt;
using maskfarm::CountTemporalMasks;

namespace {

// For each binary string of length l: the shortest run of 0s and of 1s it contains (
// it has none: INT_MAX). A string is in E(l, k0, k1) iff both minima reach k0 and k1.
std::vector<std::array<int, 2>> ShortestRuns(int l) {
  std::vector<std::array<int, 2>> result;
  result.reserve(size_t{1} << l);
  for (uint32_t s = 0; s < (1u << l); ++s) {
    std::array<int, 2> shortest = {INT_MAX, INT_MAX};
    int run = 1;
    for (int i = 1; i <= l; ++i) {
      const int prev = (s >> (i - 1)) & 1;
      if (i < l && static_cast<int>((s >> i) & 1) == prev) {
        ++run;
      } else {
        shortest[prev] = std::min(shortest[prev], run);
        run = 1;
      }
    }
    result.push_back(shortest);
  }
  return result;
}

}  // namespace

TEST_CASE("count of E equals brute-force enumeration for l <= 18, k0, k1 <= 5", "[sampler]") {
  for (int l = 1; l <= 18; ++l) {
    const auto runs = ShortestRuns(l);
    for (int k0 = 1; k0 <= 5; ++k0) {
      for (int k1 = 1; k1 <= 5; ++k1) {
        const auto expected = std::count_if(runs.begin(), runs.end(), [&](const auto& r) {
          return r[0] >= k0 && r[1] >= k1;
        });
        INFO("l=" << l << " k0=" << k0 << " k1=" << k1);
        REQUIRE(CountTemporalMasks(l, k0, k1) == BigInt(expected));
      }
    }
  }
}

TEST_CASE("the paper's example: |E(7, 2, 3)| = 9", "[sampler]") {
  REQUIRE(CountTemporalMasks(7, 2, 3) == 9);
}

TEST_CASE("counts obey T(n) = 2T(n-1) - T(n-2) + T(n-k0-k1) for n > k0 + k1", "[sampler]") {
  for (auto [k0, k1] : std::vector<std::pair<int, int>>{{1, 1}, {2, 3}, {5, 2}, {25, 25}, {7, 40}}) {
    const int k = k0 + k1;
    std::vector<BigInt> t(3 * k + 40);
    for (size_t n = 1; n < t.size(); ++n) t[n] = CountTemporalMasks(static_cast<int>(n), k0, k1);
    for (size_t n = static_cast<size_t>(k) + 1; n < t.size(); ++n) {
      INFO("k0=" << k0 << " k1=" << k1 << " n=" << n);
      REQUIRE(t[n] == 2 * t[n - 1] - t[n - 2] + t[n - static_cast<size_t>(k)]);
    }
  }
}

TEST_CASE("k0 = k1 = 1 counts every binary string, exactly, far past 64 bits", "[sampler]") {
  REQUIRE(CountTemporalMasks(200, 1, 1) == (BigInt(1) << 200));
}

TEST_CASE("counts for 10^5 frames are exact big integers", "[sampler]") {
  const BigInt count = CountTemporalMasks(100000, 25, 25);
  // The growth rate for k0 = k1 = 25 is about 1.1 per frame, so |E| has ~13,700 bits: any
  // fixed-width or floating-point count would have overflowed.
  REQUIRE(boost::multiprecision::msb(count) > 10000);
  REQUIRE(count == 2 * CountTemporalMasks(99999, 25, 25) - CountTemporalMasks(99998, 25, 25) +
                       CountTemporalMasks(99950, 25, 25));
}

TEST_CASE("empty spaces and impossible parameters are errors or zero, not crashes", "[sampler]") {
  REQUIRE(CountTemporalMasks(4, 5, 6) == 0);
  REQUIRE(CountTemporalMasks(5, 5, 6) == 1);  // 00000 alone
  REQUIRE_THROWS_WITH(CountTemporalMasks(10, 0, 3), Catch::Contains("k0 must be at least 1"));
  REQUIRE_THROWS_WITH(CountTemporalMasks(10, 3, -2), Catch::Contains("k1 must be at least 1"));
  REQUIRE_THROWS_WITH(CountTemporalMasks(0, 1, 1), Catch::Contains("length must be at least 1"));
  REQUIRE_THROWS_WITH(maskfarm::SampleSpace({4, 5, 6}), Catch::Contains("is empty"));
}
