#pragma once
// Reading one image of a sequence (colour, depth, right, mask), checked against the calibration.

#include "dataset/sequence.h"

#include <opencv2/core.hpp>

#include <string>

namespace maskfarm {

// cv::imread with `flags`. Throws std::runtime_error naming the file: "<path>: missing or
// unreadable <what>", "<path>: <what> is WxH, calibration says WxH".
cv::Mat ReadFrameImage(const std::string& path, int flags, const Calibration& calibration,
                       const std::string& what = "image");

}  // namespace maskfarm
