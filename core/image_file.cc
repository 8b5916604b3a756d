#include "core/image_file.h"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>

namespace maskfarm {
namespace {

using ReadFunction = bool (*)(const char*, int, cv::Mat*);
using WriteFunction = bool (*)(const char*, const cv::Mat*, const int*, int);

struct ImageCodecs {
  ReadFunction read = nullptr;
  WriteFunction write = nullptr;
};

constexpr const char* kPluginName = "libmaskfarm_imgcodecs.so";

// Next to the running binary (build/maskfarm), or one folder up (build/tests, build/bench).
std::vector<std::filesystem::path> PluginCandidates() {
  std::error_code error;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return {kPluginName};
  return {exe.parent_path() / kPluginName, exe.parent_path().parent_path() / kPluginName};
}

ImageCodecs LoadImageCodecs() {
  std::string tried, why;
  for (const auto& candidate : PluginCandidates()) {
    tried += (tried.empty() ? "" : ", ") + candidate.string();
    void* handle = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      if (std::filesystem::exists(candidate)) why = dlerror();
      continue;
    }
    ImageCodecs codecs{reinterpret_cast<ReadFunction>(dlsym(handle, "maskfarm_read_image")),
                       reinterpret_cast<WriteFunction>(dlsym(handle, "maskfarm_write_image"))};
    if (codecs.read && codecs.write) return codecs;
    why = candidate.string() + " lacks maskfarm_read_image/maskfarm_write_image";
  }
  throw std::runtime_error("cannot load the image codecs plugin (tried " + tried + ")" +
                           (why.empty() ? "" : ": " + why));
}

const ImageCodecs& Codecs() {
  static std::once_flag once;
  static ImageCodecs codecs;
  static std::string failure;
  std::call_once(once, [] {
    try {
      codecs = LoadImageCodecs();
    } catch (const std::exception& e) {
      failure = e.what();
    }
  });
  if (!failure.empty()) throw std::runtime_error(failure);
  return codecs;
}

}  // namespace

cv::Mat ReadImageFile(const std::string& path, int flags) {
  cv::Mat image;
  Codecs().read(path.c_str(), flags, &image);
  return image;
}

bool WriteImageFile(const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
  return Codecs().write(path.c_str(), &image, params.data(), static_cast<int>(params.size()));
}

}  // namespace maskfarm
