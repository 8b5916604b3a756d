#include "synth/sequence_writer.h"

#include "core/atomic_file.h"
#include "core/image_file.h"
#include "synth/renderer.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace maskfarm::synth {

namespace fs = std::filesystem;

namespace {

std::string FrameList(const Scene& scene, const std::string& what, const std::string& folder) {
  std::string text = "# " + what + "\n# file: 'maskfarm synth " + scene.name + " seed " +
                     std::to_string(scene.seed) + "'\n# timestamp filename\n";
  for (int f = 0; f < scene.Frames(); ++f) {
    text += FrameStem(scene, f) + " " + folder + "/" + FrameStem(scene, f) + ".png\n";
  }
  return text;
}

std::string GroundTruth(const Scene& scene) {
  std::string text = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  char line[256];
  for (int f = 0; f < scene.Frames(); ++f) {
    const Eigen::Isometry3d& pose = scene.camera_pose[static_cast<size_t>(f)];
    const Eigen::Quaterniond q(pose.linear());
    const Eigen::Vector3d& t = pose.translation();
    std::snprintf(line, sizeof line, "%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n",
                  scene.Stamp(f), t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    text += line;
  }
  return text;
}

}  // namespace

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  // Level 1: these files are written once and read thousands of times; size matters less than
  // the time to write 300 frames.
  static const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  if (!WriteImageFile(path.string(), image, params)) {
    throw std::runtime_error(path.string() + ": cannot write PNG");
  }
}

std::string OracleText(const Scene& scene) {
  std::string text = "# 1 = an object of the class moves at this frame\n# timestamp";
  for (const auto& cls : scene.classes) text += " " + cls;
  text += "\n";
  for (int f = 0; f < scene.Frames(); ++f) {
    text += FrameStem(scene, f);
    for (const auto& cls : scene.classes) text += scene.ClassMoving(cls, f) ? " 1" : " 0";
    text += "\n";
  }
  return text;
}

namespace {

nlohmann::json Calibration(const Scene& scene) {
  const PinholeCamera& c = scene.camera;
  nlohmann::json j = {{"fx", c.fx},         {"fy", c.fy},
                      {"cx", c.cx},         {"cy", c.cy},
                      {"width", c.width},   {"height", c.height},
                      {"depth_factor", kDepthFactor},
                      {"baseline", c.baseline},
                      {"mode", SensorModeName(scene.mode)},
                      {"fps", scene.fps}};
  return j;
}

void WriteFrame(const Scene& scene, int f, const fs::path& dir) {
  const std::string stem = FrameStem(scene, f);
  const RenderedView left = RenderView(scene, f);
  WritePng(dir / "rgb" / (stem + ".png"), left.image);
  if (scene.mode == SensorMode::kRgbd) {
    cv::Mat depth16;
    left.depth.convertTo(depth16, CV_16U, kDepthFactor);  // saturates beyond 13.1 m
    WritePng(dir / "depth" / (stem + ".png"), depth16);
  }
  if (scene.mode == SensorMode::kStereo) {
    WritePng(dir / "right" / (stem + ".png"), RenderView(scene, f, true).image);
  }
  for (const std::string& cls : scene.classes) {
    cv::Mat mask = cv::Mat::zeros(left.label.size(), CV_8U);
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      if (scene.objects[i].class_name == cls) mask.setTo(255, left.label == static_cast<int>(i + 1));
    }
    WritePng(dir / "masks" / cls / (stem + ".png"), mask);
  }
}

}  // namespace

std::string FrameStem(const Scene& scene, int frame) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6f", scene.Stamp(frame));
  return text;
}

// Every file of the sequence, into `staging`.
void WriteStaging(const Scene& scene, const fs::path& staging) {
  std::error_code error;
  for (const char* sub : {"rgb", "depth", "right", "masks"}) {
    const bool wanted = std::string(sub) == "rgb" || std::string(sub) == "masks" ||
                        (std::string(sub) == "depth" && scene.mode == SensorMode::kRgbd) ||
                        (std::string(sub) == "right" && scene.mode == SensorMode::kStereo);
    if (wanted && !fs::create_directories(staging / sub, error) && error) {
      throw std::runtime_error((staging / sub).string() + ": cannot create directory: " +
                               error.message());
    }
  }
  for (const auto& cls : scene.classes) fs::create_directories(staging / "masks" / cls);

  tbb::parallel_for(0, scene.Frames(), [&](int f) { WriteFrame(scene, f, staging); });

  WriteFileAtomically(staging / "rgb.txt", FrameList(scene, "color images", "rgb"));
  if (scene.mode == SensorMode::kRgbd) {
    WriteFileAtomically(staging / "depth.txt", FrameList(scene, "depth maps", "depth"));
  }
  if (scene.mode == SensorMode::kStereo) {
    WriteFileAtomically(staging / "right.txt", FrameList(scene, "right color images", "right"));
  }
  WriteFileAtomically(staging / "groundtruth.txt", GroundTruth(scene));
  WriteFileAtomically(staging / "oracle.txt", OracleText(scene));
  WriteFileAtomically(staging / "calibration.json", Calibration(scene).dump(2) + "\n");
}

void WriteSequence(const Scene& scene, const std::string& directory, const WriteOptions& options) {
  const fs::path target = fs::path(directory).lexically_normal();
  std::error_code error;
  if (fs::exists(target) && !fs::is_empty(target) && !options.overwrite) {
    throw std::runtime_error(target.string() + ": exists and is not empty (use --force to replace)");
  }
  // Unique per process, so that two writers of the same sequence never share a staging folder.
  const fs::path staging = target.string() + ".partial-" + std::to_string(::getpid());
  fs::remove_all(staging, error);
  try {
    if (options.euroc) {
      WriteEurocStaging(scene, staging, *options.euroc);
    } else {
      WriteStaging(scene, staging);
    }
    nlohmann::json about = {{"scenario", scene.name}, {"seed", scene.seed}, {"frames", scene.Frames()},
                            {"classes", scene.classes}};
    if (options.euroc) about["layout"] = "euroc";
    WriteFileAtomically(staging / "synth.json", about.dump(2) + "\n");
  } catch (...) {
    fs::remove_all(staging, error);  // a failed writer leaves nothing behind
    throw;
  }

  // Only a replacement removes what is there: a writer that was not asked to replace must never
  // delete a sequence another process finished (and may be reading) meanwhile.
  if (options.overwrite) fs::remove_all(target, error);
  fs::rename(staging, target, error);
  if (error && fs::exists(target / "synth.json")) {  // another process finished the same sequence
    fs::remove_all(staging, error);
    return;
  }
  if (error) {
    throw std::runtime_error(target.string() + ": cannot move the finished sequence into place: " +
                             error.message());
  }
}

void WritePreviewPng(const Scene& scene, int frame, const std::string& path) {
  const RenderedView view = RenderView(scene, frame);
  static const cv::Scalar kColours[] = {{40, 40, 230}, {230, 120, 30}, {40, 200, 40}, {200, 40, 200}};
  cv::Mat overlay = view.image.clone();
  std::string caption = scene.name + " frame " + std::to_string(frame) + ":";
  for (size_t c = 0; c < scene.classes.size(); ++c) {
    cv::Mat mask = cv::Mat::zeros(view.label.size(), CV_8U);
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      if (scene.objects[i].class_name == scene.classes[c]) {
        mask.setTo(255, view.label == static_cast<int>(i + 1));
      }
    }
    overlay.setTo(kColours[c % 4], mask);
    caption += " " + scene.classes[c] + (scene.ClassMoving(scene.classes[c], frame) ? " moving" : " static");
  }
  cv::addWeighted(view.image, 0.5, overlay, 0.5, 0.0, overlay);
  cv::Mat depth8, depth_colour;
  view.depth.convertTo(depth8, CV_8U, 255.0 / 8.0);  // 0..8 m
  cv::applyColorMap(255 - depth8, depth_colour, cv::COLORMAP_JET);
  cv::Mat row;
  cv::hconcat(std::vector<cv::Mat>{view.image, overlay, depth_colour}, row);
  cv::Mat canvas(row.rows + 30, row.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  row.copyTo(canvas(cv::Rect(0, 30, row.cols, row.rows)));
  cv::putText(canvas, caption + "   (image | masks | depth 0-8 m)", {8, 21},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  WritePng(path, canvas);
}

}  // namespace maskfarm::synth
