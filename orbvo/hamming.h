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

// The best and second-best distance seen, which candidate gave the best, and the pyramid levels of
// the two: the ratio test.
struct BestTwoMatches {
  int best = 256, second = 256;
  uint32_t index = 0;
  int best_level = -1, second_level = -1;

  void Offer(int distance, uint32_t candidate, int level = -1) {
    if (distance >= second) return;  // most offers (best <= second)
    if (distance < best) {
      second = best;
      second_level = best_level;
      best = distance;
      best_level = level;
      index = candidate;
    } else {
      second = distance;
      second_level = level;
    }
  }
  // Accepted when close enough and clearly better than the runner-up.
  bool Accept(int max_distance, double ratio) const { return best <= max_distance && best < ratio * second; }
  // ORB-SLAM2's projection search: a runner-up on another pyramid level is no rival (the two are
  // different scales of the image, not two candidates for one corner).
  bool AcceptAgainstSameLevel(int max_distance, double ratio) const {
    return best <= max_distance && (best_level != second_level || best <= ratio * second);
  }
};

}  // namespace maskfarm
