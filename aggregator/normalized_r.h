#pragma once

#include <Eigen/Core>

#include <vector>

namespace maskfarm {

// R with every class column min-max scaled to [0, 1].
struct NormalizedR {
  Eigen::MatrixXd values;            // frames x classes; a constant column is all 0
  std::vector<bool> informative;     // false: the column of R is constant (no evidence)
  std::vector<double> column_min;    // of R, before scaling
  std::vector<double> column_max;
};

NormalizedR NormalizeColumns(const Eigen::MatrixXd& r);

}  // namespace maskfarm
