#include "aggregator/aggregation_options.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace maskfarm {

bool NoiseModel::Significant(double s_x, double s_y) const {
  return std::abs(s_y - s_x) > std::max(sigma_r * std::abs(s_x), sigma_a);
}

void NoiseModel::Check() const {
  if (!std::isfinite(sigma_a) || sigma_a < 0) {
    throw std::invalid_argument("sigma_a must be a finite number >= 0, got " +
                                std::to_string(sigma_a));
  }
  if (!std::isfinite(sigma_r) || sigma_r < 0) {
    throw std::invalid_argument("sigma_r must be a finite number >= 0, got " +
                                std::to_string(sigma_r));
  }
}

std::vector<double> AggregationOptions::DefaultThresholds() {
  std::vector<double> thresholds;
  for (int i = 1; i <= 19; ++i) thresholds.push_back(i * 0.05);
  return thresholds;
}

void AggregationOptions::Check() const {
  noise.Check();
  if (thresholds.empty()) throw std::invalid_argument("thresholds must not be empty");
  for (double t : thresholds) {
    if (!std::isfinite(t) || t < 0 || t > 1) {
      throw std::invalid_argument("every threshold must lie in [0, 1], got " + std::to_string(t));
    }
  }
}

}  // namespace maskfarm
