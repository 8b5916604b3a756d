#pragma once
// The space E(l, k0, k1) of temporal masks for one class: binary strings of length l whose
// maximal runs of 0s are at least k0 long and whose maximal runs of 1s are at least k1 long.

#include <boost/multiprecision/cpp_int.hpp>

#include <vector>

namespace maskfarm {

using BigInt = boost::multiprecision::cpp_int;

struct SampleSpaceOptions {
  int length = 0;  // l, frames
  int k0 = 25;     // minimum run of 0s (keep)
  int k1 = 25;     // minimum run of 1s (mask)

  // Throws std::invalid_argument naming the bad value: k0, k1, length < 1, or an empty space.
  void Check() const;
};

// Exact counts of E and of its suffixes, kept as prefix sums so that a sampler can choose each
// run length with integer arithmetic only.
//
// h_v(j) = number of valid strings of length j that start with a run of value v, h_v(0) = 1.
// S_v(m) = h_v(0) + ... + h_v(m).  A string of length n starting with v has a first run of
// r >= k_v followed by a completion of length n - r starting with 1 - v, so
//   h_v(n) = S_{1-v}(n - k_v)  (0 when n < k_v)   and   |E(n)| = h_0(n) + h_1(n).
class SampleSpace {
 public:
  explicit SampleSpace(const SampleSpaceOptions& options);

  const SampleSpaceOptions& Options() const { return options_; }
  int Length() const { return options_.length; }
  int MinRun(int value) const { return value == 0 ? options_.k0 : options_.k1; }

  // |E(l, k0, k1)|.
  BigInt Count() const { return StartingWith(0, Length()) + StartingWith(1, Length()); }
  // h_v(n): strings of length n, 0 <= n <= l, that start with value v.
  BigInt StartingWith(int value, int n) const;
  // S_v(m) for -1 <= m <= l (S_v(-1) = 0).
  const BigInt& PrefixSum(int value, int m) const;

 private:
  SampleSpaceOptions options_;
  // prefix_[v][m] = S_v(m). When k0 == k1 both values share one table (half the memory).
  std::vector<BigInt> prefix_[2];
  bool shared_table_ = false;
  BigInt zero_;
};

// |E(l, k0, k1)|, zero for an empty space; throws only for k0, k1 or length < 1.
BigInt CountTemporalMasks(int length, int k0, int k1);

}  // namespace maskfarm
