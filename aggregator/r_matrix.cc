#include "aggregator/r_matrix.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace maskfarm {

namespace {

// A mask as a frames x classes matrix, without a copy: TemporalMask stores class after class,
// which is Eigen's column-major order.
using MaskView = Eigen::Map<const Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic>>;

MaskView AsMatrix(const TemporalMask& m) { return {m.bits.data(), m.frames, m.classes}; }

void CheckInputs(const std::vector<TemporalMask>& masks, const std::vector<double>& scores) {
  if (masks.size() != scores.size()) {
    throw std::invalid_argument("R needs one score per mask: " + std::to_string(masks.size()) +
                                " masks, " + std::to_string(scores.size()) + " scores");
  }
  if (masks.empty()) throw std::invalid_argument("R needs at least one sampled mask");
  for (size_t z = 1; z < masks.size(); ++z) {
    if (masks[z].frames != masks[0].frames || masks[z].classes != masks[0].classes) {
      throw std::invalid_argument("sampled mask " + std::to_string(z) + " is " +
                                  std::to_string(masks[z].frames) + "x" +
                                  std::to_string(masks[z].classes) + ", mask 0 is " +
                                  std::to_string(masks[0].frames) + "x" +
                                  std::to_string(masks[0].classes));
    }
  }
}

}  // namespace

std::vector<double> PairwiseWeights(const std::vector<double>& scores, const NoiseModel& noise) {
  const size_t q = scores.size();
  std::vector<double> weights(q, 0.0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, q), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t z = r.begin(); z != r.end(); ++z) {
      double a = 0.0;  // z as the second of the pair
      double b = 0.0;  // z as the first of the pair
      const double s_z = scores[z];
      for (size_t x = 0; x < q; ++x) {
        if (x == z) continue;
        const double s_x = scores[x];
        if (noise.Significant(s_x, s_z)) a += s_z - s_x;
        if (noise.Significant(s_z, s_x)) b += s_x - s_z;
      }
      weights[z] = a - b;
    }
  });
  return weights;
}

Eigen::MatrixXd ComputeR(const std::vector<TemporalMask>& masks, const std::vector<double>& scores,
                         const NoiseModel& noise) {
  CheckInputs(masks, scores);
  const std::vector<double> weights = PairwiseWeights(scores, noise);
  const Eigen::Index frames = masks[0].frames;
  const Eigen::Index classes = masks[0].classes;
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(frames, classes);
  // Parallel over frame blocks: each block's sum runs over z in a fixed order, so the result is
  // bit-identical for any thread count.
  constexpr Eigen::Index kBlock = 256;
  const Eigen::Index blocks = (frames + kBlock - 1) / kBlock;
  tbb::parallel_for(Eigen::Index{0}, blocks, [&](Eigen::Index block) {
    const Eigen::Index begin = block * kBlock;
    const Eigen::Index rows = std::min(kBlock, frames - begin);
    for (size_t z = 0; z < masks.size(); ++z) {
      if (weights[z] == 0.0) continue;
      r.middleRows(begin, rows).noalias() +=
          weights[z] * AsMatrix(masks[z]).middleRows(begin, rows).cast<double>();
    }
  });
  return r;
}

Eigen::MatrixXd ComputeRNaive(const std::vector<TemporalMask>& masks,
                              const std::vector<double>& scores, const NoiseModel& noise,
                              size_t first_rows) {
  CheckInputs(masks, scores);
  const size_t q = masks.size();
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(masks[0].frames, masks[0].classes);
  for (size_t x = 0; x < std::min(q, first_rows); ++x) {
    const Eigen::MatrixXd mx = AsMatrix(masks[x]).cast<double>();
    for (size_t y = 0; y < q; ++y) {
      if (x == y || !noise.Significant(scores[x], scores[y])) continue;
      r += (scores[y] - scores[x]) * (AsMatrix(masks[y]).cast<double>() - mx);
    }
  }
  return r;
}

}  // namespace maskfarm
