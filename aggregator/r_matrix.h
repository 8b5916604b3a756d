#pragma once
// The score-weighted sum of pairwise mask differences (paper, Sec. 3.2):
//   R = sum over ordered pairs x != y of g(x, y) (s_y - s_x) (y - x),
//   g(x, y) = 1 if |s_y - s_x| > max(sigma_r |s_x|, sigma_a), else 0.

#include "aggregator/aggregation_options.h"
#include "core/temporal_mask.h"

#include <Eigen/Core>

#include <vector>

namespace maskfarm {

// Per-sample weights w_z = a_z - b_z with a_z = sum_x g(x, z)(s_z - s_x) and
// b_z = sum_y g(z, y)(s_y - s_z), so that R = sum_z w_z z. O(q^2).
std::vector<double> PairwiseWeights(const std::vector<double>& scores, const NoiseModel& noise);

// R in O(q^2 + q l p). Throws std::invalid_argument when masks and scores disagree in count or
// the masks in shape.
Eigen::MatrixXd ComputeR(const std::vector<TemporalMask>& masks, const std::vector<double>& scores,
                         const NoiseModel& noise);

// The double sum as written, O(q^2 l p): the reference for tests and the benchmark. Restricting
// `first_rows` to fewer than q samples sums only the pairs whose x is among the first ones.
Eigen::MatrixXd ComputeRNaive(const std::vector<TemporalMask>& masks,
                              const std::vector<double>& scores, const NoiseModel& noise,
                              size_t first_rows = static_cast<size_t>(-1));

}  // namespace maskfarm
