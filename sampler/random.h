#pragma once
// Portable, reproducible randomness: the same key gives the same stream on every machine and
// compiler. The standard library's distributions are implementation-defined, so every mapping
// from random bits to a range is written here.

#include <boost/multiprecision/cpp_int.hpp>

#include <cstdint>
#include <string_view>

namespace maskfarm {

// SplitMix64 (Steele, Lea, Flood 2014): 64-bit state, full period, passes BigCrush. One
// generator per (seed, sequence, sample, class) key, so results do not depend on thread order.
class Rng {
 public:
  explicit Rng(uint64_t state) : state_(state) {}

  uint64_t Next();
  // Uniform in [0, bound), bound >= 1, without modulo bias (Lemire's method, exact rejection).
  uint64_t UniformBelow(uint64_t bound);
  // Uniform in [0, bound), bound >= 1, exact: rejection sampling on bit-length-masked words.
  boost::multiprecision::cpp_int UniformBelow(const boost::multiprecision::cpp_int& bound);
  // Uniform double in [0, 1) with 53 random bits.
  double UniformUnit();

 private:
  uint64_t state_;
};

// FNV-1a, 64-bit: a stable hash of a sequence name (std::hash is not portable).
uint64_t StableHash(std::string_view text);

// The generator state for one draw key. Each component goes through the SplitMix64 finaliser so
// that neighbouring indices give unrelated streams.
uint64_t StreamKey(uint64_t seed, std::string_view sequence, uint64_t sample_index,
                   uint64_t class_index);

}  // namespace maskfarm
