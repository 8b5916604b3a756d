#pragma once

#include <Eigen/Core>

#include <cstdint>

namespace maskfarm {

// One temporal mask as the aggregator sees it: frames x classes, 0 = keep, 1 = mask.
using MaskMatrix = Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic>;

}  // namespace maskfarm
