#pragma once

#include <vector>

namespace maskfarm {

// When two scores differ meaningfully: |s_y - s_x| > max(sigma_r * |s_x|, sigma_a).
struct NoiseModel {
  // Absolute noise of a sample's score (median USM over its runs). USM lives in [0, 1]; the
  // spread of one mask's runs over seeds is about 0.004 for the embedded SLAM (every mask is run
  // with the same seeds, which makes differences between masks cleaner still), so smaller
  // differences are not evidence. See docs/method.md.
  double sigma_a = 0.005;
  // Relative noise: differences below 0.5 % of the first score are ignored.
  double sigma_r = 0.005;

  bool Significant(double s_x, double s_y) const;
  void Check() const;  // throws std::invalid_argument for negative or non-finite values
};

struct AggregationOptions {
  NoiseModel noise;
  // Binarisation thresholds on the normalised R column (0.05, 0.10, ..., 0.95 by default).
  std::vector<double> thresholds = DefaultThresholds();

  static std::vector<double> DefaultThresholds();
  void Check() const;  // thresholds non-empty, each in [0, 1], finite
};

}  // namespace maskfarm
