#pragma once
// What a training run needs beside the label, per exported row (a frame the sequence kept) and per
// class of the export's column order: the frame's files, where the class is, and whether the
// label of the class says anything (docs/training.md).

#include "dataset/sequence.h"
#include "results/results.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace maskfarm {

// One class of the export's column order, as one sequence has it.
struct ExportedClass {
  std::string name;
  int column = -1;           // in the sequence's masks and label; -1: the sequence has no such class
  int present_frames = 0;    // frames whose mask holds a pixel of the class
  bool informative = false;  // the label says something: the class's masking changed scores
  std::string why_not;       // when not informative: "absent", "never present", "no evidence"
  std::vector<int> label_ids;  // the mask file holds a label image: these ids are the class
};

struct ExportedFrame {
  int list_line = 0;  // in the frame list (rgb.txt, ...), from 1
  double stamp = 0;
  std::string rgb, depth, right;   // absolute; depth/right empty when the layout has none
  std::vector<std::string> masks;  // per exported class; empty: no mask file
  std::vector<bool> present;       // per exported class: a pixel of it in the frame
};

struct TrainingFrames {
  // The images' intrinsics and depth scale as the sequence gives them: what a network needs to
  // tell the image motion a still object would have at its depth from an object's own.
  Calibration camera;
  std::vector<ExportedClass> classes;
  std::vector<ExportedFrame> frames;  // one per label row
};

// A sequence's frames in the given class order, its masks decoded; every class it has counts as
// informative (no annotation says otherwise). What `maskfarm frames` prints for predict.py.
TrainingFrames ReadTrainingFrames(const Sequence& sequence, const std::vector<std::string>& classes);

// The same for an annotated sequence, read again from its folder (the database keeps the label,
// not the files), with the annotation's evidence per class. Throws std::runtime_error naming the
// file when the folder cannot be read or no longer holds the frames that were annotated.
TrainingFrames LoadTrainingFrames(const SequenceResults& results,
                                  const std::vector<std::string>& classes);

// As the export files write them: per class {name, in_sequence, present_frames, informative,
// why_not[, label_ids]}, per frame {row, list_line, stamp, rgb[, depth][, right], masks, present}.
nlohmann::json ClassInfoJson(const TrainingFrames& frames);
nlohmann::json FrameRowsJson(const TrainingFrames& frames);
// {width, height, fx, fy, cx, cy, distortion, depth_factor[, baseline]}
nlohmann::json CameraJson(const TrainingFrames& frames);

}  // namespace maskfarm
