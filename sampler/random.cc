#include "sampler/random.h"

#include <stdexcept>
#include <vector>

namespace maskfarm {

namespace {

__extension__ typedef unsigned __int128 Uint128;  // GCC/Clang: the exact 64x64 -> 128 product

uint64_t Mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

uint64_t Rng::Next() {
  state_ += 0x9e3779b97f4a7c15ULL;
  return Mix64(state_);
}

uint64_t Rng::UniformBelow(uint64_t bound) {
  if (bound == 0) throw std::invalid_argument("Rng::UniformBelow: bound must be positive");
  // Lemire 2019: multiply-shift with rejection of the biased low region.
  Uint128 m = static_cast<Uint128>(Next()) * bound;
  auto low = static_cast<uint64_t>(m);
  if (low < bound) {
    const uint64_t threshold = (0 - bound) % bound;
    while (low < threshold) {
      m = static_cast<Uint128>(Next()) * bound;
      low = static_cast<uint64_t>(m);
    }
  }
  return static_cast<uint64_t>(m >> 64);
}

boost::multiprecision::cpp_int Rng::UniformBelow(const boost::multiprecision::cpp_int& bound) {
  using boost::multiprecision::cpp_int;
  if (bound <= 0) throw std::invalid_argument("Rng::UniformBelow: bound must be positive");
  if (bound <= std::numeric_limits<uint64_t>::max()) {
    return cpp_int(UniformBelow(static_cast<uint64_t>(bound)));
  }
  const unsigned bits = boost::multiprecision::msb(bound) + 1;
  const size_t words = (bits + 63) / 64;
  const unsigned top_bits = bits - 64 * static_cast<unsigned>(words - 1);
  const uint64_t top_mask = top_bits == 64 ? ~0ULL : ((1ULL << top_bits) - 1);
  std::vector<uint64_t> buffer(words);
  cpp_int value;
  // Each try succeeds with probability bound / 2^bits > 1/2.
  for (;;) {
    for (auto& w : buffer) w = Next();
    buffer[0] &= top_mask;  // most significant word first
    boost::multiprecision::import_bits(value, buffer.begin(), buffer.end(), 64, true);
    if (value < bound) return value;
  }
}

double Rng::UniformUnit() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

uint64_t StableHash(std::string_view text) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

uint64_t StreamKey(uint64_t seed, std::string_view sequence, uint64_t sample_index,
                   uint64_t class_index) {
  uint64_t key = Mix64(seed ^ 0x6d61736b6661726dULL);  // "maskfarm"
  key = Mix64(key ^ StableHash(sequence));
  key = Mix64(key ^ Mix64(sample_index + 0x9e3779b97f4a7c15ULL));
  key = Mix64(key ^ Mix64(class_index + 0x632be59bd9b4e019ULL));
  return key;
}

}  // namespace maskfarm
