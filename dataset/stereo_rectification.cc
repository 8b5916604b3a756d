#include "dataset/stereo_rectification.h"

#include "core/atomic_file.h"
#include "core/image_file.h"
#include "dataset/frame_image.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <filesystem>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

cv::Matx33d CameraMatrix(const Calibration& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }

void WriteWarped(const std::string& from, const std::string& to, const cv::Mat& map_x, const cv::Mat& map_y,
                 int interpolation, const Calibration& raw) {
  const cv::Mat image = ReadFrameImage(from, cv::IMREAD_UNCHANGED, raw);
  cv::Mat warped;
  cv::remap(image, warped, map_x, map_y, interpolation, cv::BORDER_CONSTANT);
  if (!WriteImageFile(to, warped, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw std::runtime_error(to + ": cannot write the rectified image");
  }
}

}  // namespace

StereoRectification ComputeRectification(const StereoRig& rig) {
  const Calibration &l = rig.left, &r = rig.right;
  if (l.width != r.width || l.height != r.height) {
    throw std::runtime_error("the stereo cameras' images differ in size: cannot rectify");
  }
  cv::Matx33d rotation;
  cv::Vec3d translation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rotation(i, j) = rig.right_from_left.linear()(i, j);
    translation[i] = rig.right_from_left.translation()(i);
  }
  if (cv::norm(translation) < 1e-6) throw std::runtime_error("the stereo cameras have no baseline: cannot rectify");
  const cv::Size size(l.width, l.height);
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(CameraMatrix(l), l.distortion, CameraMatrix(r), r.distortion, size, rotation, translation, r1,
                    r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0.0, size);
  StereoRectification out;
  cv::initUndistortRectifyMap(CameraMatrix(l), l.distortion, r1, p1, size, CV_32FC1, out.left_x, out.left_y);
  cv::initUndistortRectifyMap(CameraMatrix(r), r.distortion, r2, p2, size, CV_32FC1, out.right_x, out.right_y);
  Calibration& c = out.calibration;
  c.width = l.width, c.height = l.height;
  c.fx = p1.at<double>(0, 0), c.fy = p1.at<double>(1, 1), c.cx = p1.at<double>(0, 2), c.cy = p1.at<double>(1, 2);
  c.baseline = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
  c.depth_factor = l.depth_factor;
  // r1 turns the raw left camera's coordinates into the rectified one's: x_rect = r1 x_left.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.rectified_in_left.linear()(i, j) = r1.at<double>(j, i);
  }
  return out;
}

Sequence RectifyStereo(const Sequence& raw, const std::string& folder) {
  if (!raw.rig) return raw;
  const StereoRectification rect = ComputeRectification(*raw.rig);
  Sequence s = raw;
  s.rig.reset();
  s.calibration = rect.calibration;
  s.default_mode = SensorMode::kStereo;
  s.groundtruth_to_camera = s.groundtruth_to_camera.value_or(Eigen::Isometry3d::Identity()) * rect.rectified_in_left;
  const fs::path dir(folder);
  const auto place = [&](const std::string& sub, const std::string& path) {
    return (dir / sub / fs::path(path).filename()).string();
  };
  for (size_t f = 0; f < s.frames.size(); ++f) {
    s.frames[f].image = place("cam0", raw.frames[f].image);
    if (!raw.frames[f].right.empty()) s.frames[f].right = place("cam1", raw.frames[f].right);
  }
  for (size_t c = 0; c < s.mask_files.size(); ++c) {
    for (auto& file : s.mask_files[c]) file = file.empty() ? file : place("masks/" + s.classes[c], file);
  }
  for (auto& file : s.label_files) file = file.empty() ? file : place("labels", file);
  if (fs::exists(dir / "complete")) return s;
  for (const char* sub : {"cam0", "cam1", "labels"}) fs::create_directories(dir / sub);
  for (const auto& cls : s.classes) fs::create_directories(dir / "masks" / cls);
  const Calibration& left = raw.rig->left;
  tbb::parallel_for(size_t{0}, s.frames.size(), [&](size_t f) {
    WriteWarped(raw.frames[f].image, s.frames[f].image, rect.left_x, rect.left_y, cv::INTER_LINEAR, left);
    if (!raw.frames[f].right.empty()) {
      WriteWarped(raw.frames[f].right, s.frames[f].right, rect.right_x, rect.right_y, cv::INTER_LINEAR, raw.rig->right);
    }
    for (size_t c = 0; c < s.mask_files.size(); ++c) {
      if (!raw.mask_files[c][f].empty()) {
        WriteWarped(raw.mask_files[c][f], s.mask_files[c][f], rect.left_x, rect.left_y, cv::INTER_NEAREST, left);
      }
    }
    if (f < raw.label_files.size() && !raw.label_files[f].empty()) {
      WriteWarped(raw.label_files[f], s.label_files[f], rect.left_x, rect.left_y, cv::INTER_NEAREST, left);
    }
  });
  WriteFileAtomically((dir / "complete").string(), "rectified by maskfarm\n");
  return s;
}

}  // namespace maskfarm
