#pragma once
// What `maskfarm check` and `maskfarm annotate` verify before a sequence is annotated: that the
// farm can use it, and what it found (docs/dataset.md, "Bring your own data"). A sequence the
// farm cannot use gets a reason, never a label.

#include "dataset/sequence_reader.h"

#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

struct CheckOptions {
  // Ground truth must associate (TUM's rule, 0.02 s) with at least this share of the frames:
  // below it, runs are scored on the few frames it covers.
  double min_groundtruth_coverage = 0.9;
  // Frames of the list left out (no depth near them) make the sequence unusable unless allowed;
  // then the export maps its rows to the list's lines.
  bool allow_dropped_frames = false;
  void Check() const;  // throws std::invalid_argument
};

struct ClassCheck {
  std::string name;
  int frames_with_file = 0;  // frames with a mask file (class files) or a label image
  int frames_present = 0;    // frames where the class has a pixel
  double mean_area = 0;      // share of the image it covers, over the frames where present
};

struct SequenceCheck {
  std::string name;
  std::string root;
  std::string layout;  // empty when unreadable
  int frames_listed = 0;
  int frames = 0;      // kept (paired)
  int depth_paired = 0;
  std::vector<DroppedFrame> dropped;
  std::vector<ClassCheck> classes;
  std::string calibration_source;
  std::vector<std::string> calibration_keys;
  std::string groundtruth;      // the file, empty when none
  double groundtruth_coverage = 0;  // share of frames associated with a ground-truth stamp
  // When no frame associates: the ground truth's first stamp minus the first frame's (a clock).
  std::optional<double> clock_offset;
  std::vector<std::string> problems;  // each makes the sequence unusable; one line each
  std::vector<std::string> warnings;
  bool Usable() const { return problems.empty(); }
};

// Reads every mask once (in parallel), the ground truth, and applies the options' rules.
SequenceCheck CheckSequence(const Sequence& sequence, const CheckOptions& options);
// A sequence whose folder could not be read: its error is the problem.
SequenceCheck CheckUnreadable(const UnreadableSequence& unreadable);
// Every sequence of a scan (only `names` when given; an unknown name throws).
std::vector<SequenceCheck> CheckDataset(const DatasetScan& scan, const std::vector<std::string>& names,
                                        const CheckOptions& options);

// The first problem, prefixed with the sequence's name: what annotate reports for a skipped one.
std::string Verdict(const SequenceCheck& check);
// A report per sequence: text for people, JSON (an array) for programs.
std::string FormatCheck(const SequenceCheck& check);
std::string CheckJson(const std::vector<SequenceCheck>& checks, const std::vector<std::string>& warnings);

}  // namespace maskfarm
