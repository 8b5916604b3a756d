// R matrix benchmark: q = 1000 samples, l = 10,000 frames, p = 7 classes; the fast
// O(q^2 + q l p) form against the naive O(q^2 l p) double sum, as a ratio.
//
// The naive sum costs ~7e10 multiply-adds; by default it is timed on the pairs of the first
// `naive_rows` samples (all q partners each) and scaled by q / naive_rows, which is exact for its
// cost (every x row does the same work). Pass `--full` to time it whole.
#include "aggregator/r_matrix.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>

int main(int argc, char** argv) {
  const bool full = argc > 1 && std::strcmp(argv[1], "--full") == 0;
  const int q = 1000, frames = 10000, classes = 7;
  std::mt19937_64 rng(3);
  std::bernoulli_distribution bit(0.5);
  std::uniform_real_distribution<double> score(0.2, 0.9);
  std::vector<maskfarm::TemporalMask> masks;
  std::vector<double> scores;
  for (int z = 0; z < q; ++z) {
    maskfarm::TemporalMask m(frames, classes);
    for (uint8_t& b : m.bits) b = bit(rng);
    masks.push_back(std::move(m));
    scores.push_back(score(rng));
  }
  const maskfarm::NoiseModel noise;
  using clock = std::chrono::steady_clock;

  auto t0 = clock::now();
  const Eigen::MatrixXd fast = maskfarm::ComputeR(masks, scores, noise);
  const double fast_s = std::chrono::duration<double>(clock::now() - t0).count();

  const size_t naive_rows = full ? q : 10;
  t0 = clock::now();
  const Eigen::MatrixXd partial = maskfarm::ComputeRNaive(masks, scores, noise, naive_rows);
  const double naive_measured = std::chrono::duration<double>(clock::now() - t0).count();
  const double naive_s = naive_measured * static_cast<double>(q) / static_cast<double>(naive_rows);

  std::printf("R matrix q=%d l=%d p=%d: fast %.3f s, naive %.1f s%s (%.3f s for %zu of %d rows), "
              "ratio naive/fast = %.0fx; |R| = %.3g, |R naive, partial| = %.3g\n",
              q, frames, classes, fast_s, naive_s, full ? "" : " extrapolated", naive_measured,
              naive_rows, q, naive_s / fast_s, fast.norm(), partial.norm());
  return 0;
}
