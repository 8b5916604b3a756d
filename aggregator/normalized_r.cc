#include "aggregator/normalized_r.h"

namespace maskfarm {

NormalizedR NormalizeColumns(const Eigen::MatrixXd& r) {
  NormalizedR result;
  result.values = Eigen::MatrixXd::Zero(r.rows(), r.cols());
  for (Eigen::Index c = 0; c < r.cols(); ++c) {
    const double lo = r.rows() > 0 ? r.col(c).minCoeff() : 0.0;
    const double hi = r.rows() > 0 ? r.col(c).maxCoeff() : 0.0;
    result.column_min.push_back(lo);
    result.column_max.push_back(hi);
    // Exact equality on purpose: any spread, however small, is an ordering of the frames that
    // the thresholds can use; only a column without any spread carries no evidence.
    const bool informative = hi > lo;
    result.informative.push_back(informative);
    if (informative) result.values.col(c) = (r.col(c).array() - lo) / (hi - lo);
  }
  return result;
}

}  // namespace maskfarm
