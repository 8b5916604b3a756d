#pragma once

#include "dataset/sequence.h"

#include <opencv2/core.hpp>

namespace maskfarm {

// The semantic mask of class `cls` at `frame`: CV_8U, nonzero = class. An empty Mat when the
// frame has no mask for the class (the class is absent). Throws std::runtime_error naming the file
// when it cannot be decoded or its size differs from the calibration's.
cv::Mat LoadClassMask(const Sequence& sequence, int frame, int cls);

}  // namespace maskfarm
