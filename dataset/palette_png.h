#pragma once
// Palette (indexed-colour) PNGs, as VOC-style segmenters write their label images: OpenCV
// decodes them to colours, so the palette is read here to turn the colours back into the indices,
// which are the class ids.

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

// The palette of a PNG file of colour type 3 (indexed), as BGR colours in index order; nothing
// when the file is not an indexed PNG. Throws std::runtime_error naming the file when it is an
// indexed PNG without a readable palette.
std::optional<std::vector<cv::Vec3b>> ReadPngPalette(const std::string& path);

// The indices of a decoded indexed image (CV_8UC3, BGR): CV_8U, each pixel the first palette
// index of its colour. Throws naming `path` when a colour is not in the palette.
cv::Mat PaletteIndices(const cv::Mat& bgr, const std::vector<cv::Vec3b>& palette, const std::string& path);

}  // namespace maskfarm
