// The plugin behind core/image_file.h: the only code that links OpenCV's imgcodecs. Plain C
// entry points, so that finding them needs no C++ name mangling.
#include <opencv2/imgcodecs.hpp>

extern "C" {

__attribute__((visibility("default"))) bool maskfarm_read_image(const char* path, int flags, cv::Mat* out) {
  try {
    *out = cv::imread(path, flags);
    return !out->empty();
  } catch (const cv::Exception&) {
    return false;
  }
}

__attribute__((visibility("default"))) bool maskfarm_write_image(const char* path, const cv::Mat* image,
                                                                const int* params, int param_count) {
  try {
    return cv::imwrite(path, *image, std::vector<int>(params, params + param_count));
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // extern "C"
