#include "sampler/sample_space.h"

#include <stdexcept>
#include <string>

namespace maskfarm {

namespace {

void CheckPositive(const char* name, int value) {
  if (value < 1) {
    throw std::invalid_argument(std::string(name) + " must be at least 1, got " +
                                std::to_string(value));
  }
}

}  // namespace

void SampleSpaceOptions::Check() const {
  CheckPositive("length", length);
  CheckPositive("k0", k0);
  CheckPositive("k1", k1);
  if (length < std::min(k0, k1)) {
    throw std::invalid_argument("E(l=" + std::to_string(length) + ", k0=" + std::to_string(k0) +
                                ", k1=" + std::to_string(k1) +
                                ") is empty: a sequence shorter than min(k0, k1) has no valid "
                                "temporal mask");
  }
}

SampleSpace::SampleSpace(const SampleSpaceOptions& options) : options_(options) {
  options_.Check();
  const int l = options_.length;
  shared_table_ = options_.k0 == options_.k1;
  const int tables = shared_table_ ? 1 : 2;
  for (int v = 0; v < tables; ++v) {
    prefix_[v].reserve(static_cast<size_t>(l) + 1);
    prefix_[v].emplace_back(1);  // S_v(0) = h_v(0) = 1
  }
  for (int m = 1; m <= l; ++m) {
    // Both tables advance together: h_v(m) needs S_{1-v} only up to m - k_v < m.
    for (int v = 0; v < tables; ++v) {
      BigInt next = prefix_[v].back();
      next += StartingWith(v, m);
      prefix_[v].push_back(std::move(next));
    }
  }
}

BigInt SampleSpace::StartingWith(int value, int n) const {
  if (n == 0) return 1;
  const int k = MinRun(value);
  if (n < k) return 0;
  return PrefixSum(1 - value, n - k);
}

const BigInt& SampleSpace::PrefixSum(int value, int m) const {
  if (m < 0) return zero_;
  const auto& table = prefix_[shared_table_ ? 0 : value];
  return table[static_cast<size_t>(m)];
}

BigInt CountTemporalMasks(int length, int k0, int k1) {
  CheckPositive("length", length);
  CheckPositive("k0", k0);
  CheckPositive("k1", k1);
  // Once l >= min(k0, k1) the constant string of the shorter-run value is valid, so the
  // space is empty exactly below that length.
  if (length < std::min(k0, k1)) return 0;
  return SampleSpace(SampleSpaceOptions{length, k0, k1}).Count();
}

}  // namespace maskfarm
