#pragma once
// Descriptor distances for 256-bit ORB descriptors.

#include <cstdint>
#include <cstring>

namespace maskfarm {

inline int HammingDistance(const uint8_t* a, const uint8_t* b) {
  int d = 0;
  for (int i = 0; i < 32; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

// The best and second-best distance seen, and which candidate gave the best: the ratio test.
struct BestTwoMatches {
  int best = 256, second = 256;
  uint32_t index = 0;

  void Offer(int distance, uint32_t candidate) {
    if (distance < best) {
      second = best;
      best = distance;
      index = candidate;
    } else if (distance < second) {
      second = distance;
    }
  }
  // Accepted when close enough and clearly better than the runner-up.
  bool Accept(int max_distance, double ratio) const { return best <= max_distance && best < ratio * second; }
};

}  // namespace maskfarm
