#include "dataset/frame_image.h"

#include "core/image_file.h"


#include <stdexcept>

namespace maskfarm {

cv::Mat ReadFrameImage(const std::string& path, int flags, const Calibration& calibration,
                       const std::string& what) {
  const cv::Mat image = ReadImageFile(path, flags);
  if (image.empty()) throw std::runtime_error(path + ": missing or unreadable " + what);
  if (image.cols != calibration.width || image.rows != calibration.height) {
    throw std::runtime_error(path + ": " + what + " is " + std::to_string(image.cols) + "x" +
                             std::to_string(image.rows) + ", calibration says " +
                             std::to_string(calibration.width) + "x" +
                             std::to_string(calibration.height));
  }
  return image;
}

}  // namespace maskfarm
