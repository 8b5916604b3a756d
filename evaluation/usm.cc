#include "evaluation/usm.h"

#include "core/enum_names.h"

#include <cmath>
#include <numeric>
#include <stdexcept>

namespace maskfarm {

namespace {

constexpr EnumName<DatasetKind> kDatasetKindNames[] = {{DatasetKind::kIndoor, "indoor"},
                                                       {DatasetKind::kKitti, "kitti"}};

}  // namespace

DatasetKind ParseDatasetKind(const std::string& name) {
  return ParseName(kDatasetKindNames, name, "dataset kind");
}

double DefaultLambda(DatasetKind kind) { return kind == DatasetKind::kKitti ? 0.1 : 10.0; }

double LambdaFromMeanAte(const std::vector<double>& ate_rmse) {
  if (ate_rmse.empty()) throw std::invalid_argument("lambda from mean ATE needs at least one ATE");
  const double mean =
      std::accumulate(ate_rmse.begin(), ate_rmse.end(), 0.0) / static_cast<double>(ate_rmse.size());
  if (!(mean > 0) || !std::isfinite(mean)) {
    throw std::invalid_argument("lambda from mean ATE needs a positive mean ATE RMSE");
  }
  return 0.1 / mean;
}

double Usm(double tracking_rate, double ate_rmse, double lambda) {
  return tracking_rate * std::exp(-lambda * ate_rmse);
}

std::optional<double> RunUsm(double tracking_rate, std::optional<double> ate_rmse, double lambda) {
  if (tracking_rate <= 0.0) return 0.0;
  if (!ate_rmse) return std::nullopt;
  return Usm(tracking_rate, *ate_rmse, lambda);
}

}  // namespace maskfarm
