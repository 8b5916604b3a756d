#pragma once
// Writes a rendered scene in the dataset layout the farm reads (docs/dataset.md).

#include "synth/euroc_layout.h"
#include "synth/scene.h"

#include <filesystem>
#include <optional>
#include <string>

namespace maskfarm::synth {

constexpr double kDepthFactor = 5000.0;  // TUM RGB-D: 16-bit depth PNG, value / 5000 = metres

struct WriteOptions {
  bool overwrite = false;  // replace an existing non-empty directory
  std::optional<EurocOptions> euroc;  // the EuRoC layout (synth/euroc_layout.h) instead of TUM's
};

// Renders every frame (in parallel) and writes the sequence into `directory`. Throws
// std::runtime_error naming the path when it cannot be written. The directory is assembled beside
// the target and renamed into place at the end, so an interrupted run leaves no half sequence.
void WriteSequence(const Scene& scene, const std::string& directory, const WriteOptions& options);

// A picture of one frame for people: the image, the semantic masks over it (one colour per
// class) and the depth, side by side, with the frame's oracle state in the caption.
void WritePreviewPng(const Scene& scene, int frame, const std::string& path);

// A PNG written fast (level 1: these files are written once and read thousands of times). Throws
// std::runtime_error naming the path.
void WritePng(const std::filesystem::path& path, const cv::Mat& image);

// oracle.txt: per frame its stamp and, per class, 1 when an object of the class moves.
std::string OracleText(const Scene& scene);

// The frame stem (file name without extension) of a frame: its stamp, "%.6f".
std::string FrameStem(const Scene& scene, int frame);

}  // namespace maskfarm::synth
