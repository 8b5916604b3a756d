#pragma once
// The Unified SLAM Metric (paper, Sec. 3.3): USM_lambda(ATE, TR) = TR * exp(-lambda * ATE).

#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

// lambda in 1/m. The paper: 10 for indoor sequences (TUM RGB-D, ConsInv, EuRoC-scale rooms),
// whose ATE RMSE is about 1 cm; 0.1 for KITTI, whose ATE RMSE is about 1 m.
enum class DatasetKind { kIndoor, kKitti };
DatasetKind ParseDatasetKind(const std::string& name);  // "indoor", "kitti"
double DefaultLambda(DatasetKind kind);

// The paper's rule lambda = 0.1 / (mean ATE RMSE over the dataset), so that a typical run has
// USM ~ TR (1 - 0.1). Throws std::invalid_argument for no values or a mean that is not > 0.
double LambdaFromMeanAte(const std::vector<double>& ate_rmse);

// TR * exp(-lambda * ATE).
double Usm(double tracking_rate, double ate_rmse, double lambda);

// The USM of a run: 0 when nothing was tracked; absent when poses exist but their ATE does not
// (too few pairs, degenerate alignment).
std::optional<double> RunUsm(double tracking_rate, std::optional<double> ate_rmse, double lambda);

}  // namespace maskfarm
