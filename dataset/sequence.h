#pragma once
// A sequence as the farm sees it, whatever layout it came in: frames with their image files,
// the camera calibration, semantic masks per class, and ground truth when there is some.

#include "core/sensor_mode.h"
#include "core/temporal_mask.h"
#include "evaluation/trajectory_io.h"
#include "evaluation/usm.h"

#include <Eigen/Geometry>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

enum class SequenceLayout { kTum, kKitti, kEuroc, kSynthetic };
std::string LayoutName(SequenceLayout layout);

struct Calibration {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // OpenCV order (k1 k2 p1 p2 [k3]); empty: none
  double depth_factor = 5000.0;    // depth PNG value per metre
  double baseline = 0.0;           // stereo, metres (rectified pair)
};

// A stereo pair as recorded, not rectified (EuRoC): each camera's intrinsics and distortion, and
// where the right camera is. RectifyStereo (dataset/stereo_rectification.h) makes the sequence a
// stereo SLAM reads.
struct StereoRig {
  Calibration left, right;
  Eigen::Isometry3d right_from_left = Eigen::Isometry3d::Identity();  // a left-camera point, in the right camera's frame
};

struct SequenceFrame {
  double stamp = 0;
  int line = 0;       // the frame's line in its list (rgb.txt, times.txt, cam0/data.csv), from 1
  std::string image;  // absolute paths; empty when the frame has no such file
  std::string depth;
  std::string right;
};

// A frame of the list that the sequence does not keep, and why (e.g. no depth image near it).
struct DroppedFrame {
  int line = 0;  // in the frame list
  std::string file;
  std::string reason;
};

// What a mask folder (masks/<class>/ or labels/) holds against the frames: how many of its files
// are some frame's mask, and the names of a few that are none.
struct MaskFolder {
  std::string path;
  int files = 0;
  int matched = 0;
  std::vector<std::string> unmatched;  // at most kUnmatchedShown names, sorted
  static constexpr size_t kUnmatchedShown = 3;
};

// Where a frame's semantic mask for a class comes from.
enum class MaskSource {
  kNone,        // the sequence has no masks
  kClassFiles,  // masks/<class>/<frame stem>.png, nonzero = class
  kLabelImage,  // labels/<frame stem>.png + classes.json (label id -> class name)
};

struct Sequence {
  std::string name;
  std::string root;
  SequenceLayout layout = SequenceLayout::kTum;
  SensorMode default_mode = SensorMode::kRgbd;  // the richest mode the files support
  Calibration calibration;
  std::vector<SequenceFrame> frames;

  std::vector<std::string> classes;  // column order of temporal masks
  MaskSource mask_source = MaskSource::kNone;
  // kClassFiles: mask_files[c][f] (empty: no mask, the class is absent from that frame).
  std::vector<std::vector<std::string>> mask_files;
  // kLabelImage: label_files[f] and, per class, the label ids that belong to it.
  std::vector<std::string> label_files;
  std::vector<std::vector<int>> class_labels;
  size_t frames_without_masks = 0;  // frames that lack a mask file for at least one class
  std::vector<MaskFolder> mask_folders;  // kClassFiles: one per class; kLabelImage: labels/

  int frames_listed = 0;              // lines of the frame list, kept or not
  std::vector<DroppedFrame> dropped;  // listed frames the sequence does not keep
  std::string calibration_source;     // the file the calibration came from (or what it was)
  std::vector<std::string> calibration_keys;  // the keys that file gave
  std::vector<std::string> warnings;  // what the reader skipped or guessed, one line each

  std::string groundtruth;  // path, empty when absent
  TrajectoryFormat groundtruth_format = TrajectoryFormat::kTum;
  std::string groundtruth_times;  // KITTI times.txt when the ground truth is a KITTI pose file
  // The camera's pose in the frame the ground truth follows (EuRoC's cam0 T_BS: the ground truth
  // is the body's, the IMU's); ReadGroundTruth turns it into the camera's. None: the ground truth
  // is the camera's.
  std::optional<Eigen::Isometry3d> groundtruth_to_camera;
  std::string oracle;             // synthetic: oracle.txt
  std::optional<StereoRig> rig;   // an unrectified pair (its frames' `right` are the raw images)

  int Frames() const { return static_cast<int>(frames.size()); }
  int Classes() const { return static_cast<int>(classes.size()); }
  std::vector<double> Stamps() const;
  bool Supports(SensorMode mode) const;
};

// KITTI or indoor: what the default USM lambda depends on.
DatasetKind DatasetKindOf(const Sequence& sequence);

// The motion truth of a synthetic sequence (oracle.txt) as a temporal mask: 1 where the class
// moves, in the given class order (a class the file does not list never moves). Throws
// std::runtime_error naming the file when it cannot be read or its rows do not match `frames`.
TemporalMask ReadOracleFile(const std::string& path, const std::vector<std::string>& classes,
                            int frames);
// The same for a sequence's own oracle.txt.
TemporalMask ReadOracle(const Sequence& sequence);

}  // namespace maskfarm
