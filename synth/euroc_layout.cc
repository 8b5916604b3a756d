#include "synth/euroc_layout.h"

#include "core/atomic_file.h"
#include "core/image_file.h"
#include "synth/renderer.h"
#include "synth/sequence_writer.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace maskfarm::synth {

namespace fs = std::filesystem;

namespace {

constexpr int kMargin = 48;  // rendered beyond the image, so distortion pulls in no border

Eigen::Matrix3d Turn(double yaw_deg, double pitch_deg) {
  return (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

long long Nanoseconds(const Scene& scene, int frame) { return std::llround(scene.Stamp(frame) * 1e9); }

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", v);
  return text;
}

std::string SensorYaml(const Scene& scene, const EurocOptions& o, const Eigen::Isometry3d& in_body) {
  const PinholeCamera& c = scene.camera;
  std::string t;
  const Eigen::Matrix4d m = in_body.matrix();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) t += (i + j ? ", " : "") + Number(m(i, j));
  }
  return "# maskfarm synth " + scene.name + " seed " + std::to_string(scene.seed) +
         ": a camera of the EuRoC layout\nsensor_type: camera\ncomment: synthetic\n"
         "T_BS:\n  cols: 4\n  rows: 4\n  data: [" + t + "]\nrate_hz: " + Number(scene.fps) +
         "\nresolution: [" + std::to_string(c.width) + ", " + std::to_string(c.height) +
         "]\ncamera_model: pinhole\nintrinsics: [" + Number(c.fx) + ", " + Number(c.fy) + ", " + Number(c.cx) +
         ", " + Number(c.cy) + "]\ndistortion_model: radial-tangential\ndistortion_coefficients: [" +
         Number(o.k1) + ", " + Number(o.k2) + ", " + Number(o.p1) + ", " + Number(o.p2) + "]\n";
}

// For every pixel of the distorted image, where it lies in the (margin-enlarged) pinhole render.
struct DistortionMaps {
  cv::Mat x, y;
};

DistortionMaps MakeDistortionMaps(const PinholeCamera& c, const EurocOptions& o) {
  std::vector<cv::Point2f> distorted;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) distorted.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  const cv::Matx33d k(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  std::vector<cv::Point2f> ideal;
  cv::undistortPoints(distorted, ideal, k, std::vector<double>{o.k1, o.k2, o.p1, o.p2}, cv::noArray(), k);
  DistortionMaps maps{cv::Mat(c.height, c.width, CV_32F), cv::Mat(c.height, c.width, CV_32F)};
  for (int v = 0, i = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u, ++i) {
      maps.x.at<float>(v, u) = ideal[static_cast<size_t>(i)].x + kMargin;
      maps.y.at<float>(v, u) = ideal[static_cast<size_t>(i)].y + kMargin;
    }
  }
  return maps;
}

// Motion blur: a line kernel along the image motion of the view's centre over half a frame time.
cv::Mat MotionBlurred(const Scene& scene, int frame, const cv::Mat& image, float centre_depth) {
  if (frame == 0 || !(centre_depth > 0)) return image;
  const PinholeCamera& c = scene.camera;
  const Eigen::Vector3d point = scene.camera_pose[static_cast<size_t>(frame)] * Eigen::Vector3d(0, 0, centre_depth);
  const Eigen::Vector3d before = scene.camera_pose[static_cast<size_t>(frame - 1)].inverse() * point;
  const Eigen::Vector2d shift(c.fx * before.x() / before.z(), c.fy * before.y() / before.z());
  const double length = 0.5 * shift.norm();
  if (length < 1.0) return image;
  const int size = 2 * static_cast<int>(std::ceil(length)) + 1;
  cv::Mat kernel = cv::Mat::zeros(size, size, CV_32F);
  const cv::Point2d centre(size / 2, size / 2), step = cv::Point2d(shift.x(), shift.y()) * (0.5 / shift.norm());
  cv::line(kernel, centre - step * length, centre + step * length, cv::Scalar(1.0), 1, cv::LINE_AA);
  kernel /= cv::sum(kernel)[0];
  cv::Mat blurred;
  cv::filter2D(image, blurred, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  return blurred;
}

double Exposure(const Scene& scene, int frame) {
  return 1.0 + 0.18 * std::sin(2 * M_PI * frame / (4.0 * scene.fps)) + (frame / static_cast<int>(scene.fps)) % 3 * 0.04;
}

cv::Mat Grey(const Scene& scene, int frame, const cv::Mat& bgr, const EurocOptions& o, float centre_depth) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  if (!o.degrade) return grey;
  grey = MotionBlurred(scene, frame, grey, centre_depth);
  grey.convertTo(grey, CV_8U, Exposure(scene, frame));
  return grey;
}

void WriteEurocFrame(const Scene& wide, const Scene& scene, int f, const DistortionMaps& maps, const EurocOptions& o,
                     const fs::path& dir) {
  const std::string name = std::to_string(Nanoseconds(scene, f)) + ".png";
  const RenderedView left = RenderView(wide, f), right = RenderView(wide, f, true);
  const float centre_depth = left.depth.at<float>(left.depth.rows / 2, left.depth.cols / 2);
  for (const auto& [view, cam] : {std::pair{&left, "cam0"}, std::pair{&right, "cam1"}}) {
    cv::Mat distorted;
    cv::remap(view->image, distorted, maps.x, maps.y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    WritePng(dir / "mav0" / cam / "data" / name, Grey(scene, f, distorted, o, centre_depth));
  }
  cv::Mat label;
  cv::remap(left.label, label, maps.x, maps.y, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  for (const std::string& cls : scene.classes) {
    cv::Mat mask = cv::Mat::zeros(label.size(), CV_8U);
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      if (scene.objects[i].class_name == cls) mask.setTo(255, label == static_cast<int>(i + 1));
    }
    WritePng(dir / "masks" / cls / name, mask);
  }
}

std::string CameraList(const Scene& scene) {
  std::string text = "#timestamp [ns],filename\n";
  for (int f = 0; f < scene.Frames(); ++f) {
    text += std::to_string(Nanoseconds(scene, f)) + "," + std::to_string(Nanoseconds(scene, f)) + ".png\n";
  }
  return text;
}

// The body's poses: the camera's, times cam0's pose in the body, inverted.
std::string BodyGroundTruth(const Scene& scene) {
  std::string text = "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
                     "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
                     "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
                     "b_a_RS_S_z [m s^-2]\n";
  const Eigen::Isometry3d camera_in_body = EurocOptions::LeftInBody();
  char line[320];
  for (int f = 0; f < scene.Frames(); ++f) {
    const Eigen::Isometry3d body = scene.camera_pose[static_cast<size_t>(f)] * camera_in_body.inverse();
    const Eigen::Quaterniond q(body.linear());
    const Eigen::Vector3d& t = body.translation();
    std::snprintf(line, sizeof line, "%lld,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,0,0,0,0,0,0,0,0,0\n",
                  Nanoseconds(scene, f), t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z());
    text += line;
  }
  return text;
}

}  // namespace

Eigen::Isometry3d EurocOptions::RightInLeft(double baseline) const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Turn(right_yaw_deg, right_pitch_deg);
  pose.translation() = Eigen::Vector3d(baseline, 0, 0) + right_offset;
  return pose;
}

Eigen::Isometry3d EurocOptions::LeftInBody() {
  Eigen::Matrix3d r;
  r << 0.0148655429818, -0.999880929698, 0.00414029679422, 0.999557249008, 0.0149672133247, 0.025715529948,
      -0.0257744366974, 0.00375618835797, 0.999660727178;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = svd.matrixU() * svd.matrixV().transpose();  // exactly a rotation
  pose.translation() = Eigen::Vector3d(-0.0216401454975, -0.064676986768, 0.00981073058949);
  return pose;
}

void WriteEurocStaging(const Scene& scene, const fs::path& staging, const EurocOptions& options) {
  for (const char* cam : {"cam0", "cam1"}) fs::create_directories(staging / "mav0" / cam / "data");
  fs::create_directories(staging / "mav0" / "state_groundtruth_estimate0");
  for (const auto& cls : scene.classes) fs::create_directories(staging / "masks" / cls);
  Scene wide = scene;
  wide.camera.width += 2 * kMargin, wide.camera.height += 2 * kMargin;
  wide.camera.cx += kMargin, wide.camera.cy += kMargin;
  const Eigen::Isometry3d right_in_left = options.RightInLeft(scene.camera.baseline);
  wide.camera.right_in_left = right_in_left;
  const DistortionMaps maps = MakeDistortionMaps(scene.camera, options);
  tbb::parallel_for(0, scene.Frames(), [&](int f) { WriteEurocFrame(wide, scene, f, maps, options, staging); });
  for (const char* cam : {"cam0", "cam1"}) {
    WriteFileAtomically(staging / "mav0" / cam / "data.csv", CameraList(scene));
  }
  WriteFileAtomically(staging / "mav0" / "cam0" / "sensor.yaml", SensorYaml(scene, options, EurocOptions::LeftInBody()));
  WriteFileAtomically(staging / "mav0" / "cam1" / "sensor.yaml",
                      SensorYaml(scene, options, EurocOptions::LeftInBody() * right_in_left));
  WriteFileAtomically(staging / "mav0" / "state_groundtruth_estimate0" / "data.csv", BodyGroundTruth(scene));
  WriteFileAtomically(staging / "oracle.txt", OracleText(scene));
}

}  // namespace maskfarm::synth
