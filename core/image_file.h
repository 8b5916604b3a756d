#pragma once
// Reading and writing image files (PNG, JPEG, ...) through OpenCV's imgcodecs, which maskfarm
// loads only in the processes that touch an image file.
//
// Why not link it: Debian's libopencv_imgcodecs pulls in GDAL, Poppler, HDF5 and ~115 other
// shared libraries, and loading them costs ~0.14 s at every process start — more than the rest
// of a merge step, a status query or a worker that reads the feature cache does in total. The
// codecs live in a plugin (libmaskfarm_imgcodecs.so, next to the maskfarm binary) opened on the
// first call here.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace maskfarm {

// cv::imread(path, flags): an empty matrix if the file is missing or cannot be decoded. Flags
// are OpenCV's cv::IMREAD_* values (opencv2/imgcodecs.hpp may be included for the constants).
cv::Mat ReadImageFile(const std::string& path, int flags);

// cv::imwrite(path, image, params): false if the file cannot be written or encoded.
bool WriteImageFile(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {});

}  // namespace maskfarm
