#pragma once
// Finding and reading sequences. Every error names the file and the problem.

#include "dataset/sequence.h"

#include <filesystem>
#include <string>
#include <vector>

namespace maskfarm {

// The layout of one sequence folder: TUM RGB-D (rgb.txt), the synthetic layout (rgb.txt plus
// oracle.txt or synth.json), KITTI odometry (times.txt and image_0/), EuRoC ASL (mav0/).
// Throws std::runtime_error when the folder is none of these.
SequenceLayout DetectLayout(const std::string& directory);

// Reads one sequence folder: frame lists, calibration, masks, ground truth. Checks that every
// listed image exists (it does not decode them: the feature cache does, and checks sizes).
Sequence ReadSequence(const std::string& directory);

// A sequence folder that could not be read, and why (one line naming the file).
struct UnreadableSequence {
  std::string name;
  std::string root;
  std::string error;
};

struct DatasetScan {
  std::vector<Sequence> sequences;  // sorted by name
  std::vector<UnreadableSequence> unreadable;
  std::vector<std::string> warnings;  // folders skipped: hidden, links to folders already seen
};

// The sequences of a dataset folder: the folder itself when it is a sequence, else every
// sub-folder (two levels, so `dataset/sequences/00` is found) that is one, each named by its path
// below the dataset folder ("sequences/00"). A folder that fails to read is listed with its error;
// the others are read. Throws when the folder is missing or holds no sequence.
DatasetScan ScanDataset(const std::string& dataset);

// The same, throwing the first unreadable sequence's error.
std::vector<Sequence> FindSequences(const std::string& dataset);

// The sequence's ground truth (duplicate stamps resolved as evaluate_ate.py does). Throws when the
// sequence has none.
Trajectory ReadGroundTruth(const Sequence& sequence);

// Layout readers, used by ReadSequence.
Sequence ReadTumSequence(const std::string& directory, SequenceLayout layout);
Sequence ReadKittiSequence(const std::string& directory);
Sequence ReadEurocSequence(const std::string& directory);

// A hidden file or folder (".name", as .ipynb_checkpoints): never a sequence, a class or a mask.
bool IsHidden(const std::filesystem::path& path);

// Semantic masks beside the frames (masks/<class>/<stem>.png or labels/ with classes.json); fills
// classes, mask_source, mask_files / label_files, frames_without_masks. `stems` are the frames'
// image file names without extension.
void AttachSemanticMasks(Sequence& sequence, const std::vector<std::string>& stems);

}  // namespace maskfarm
