#pragma once
// A sequence checked and made ready for the farm before the database is touched: its input
// validated, its data hash, its USM lambda and (for orbvo) its feature cache.

#include "annotator/farm_config.h"
#include "dataset/sequence.h"

#include <optional>
#include <string>

namespace maskfarm {

struct PreparedSequence {
  Sequence sequence;
  SensorMode mode = SensorMode::kRgbd;
  double lambda = 0.0;     // USM, 1/m
  std::string data_hash;   // the identity of the input (DataHash)
  std::string cache_path;  // orbvo's feature cache; empty for external SLAMs
  std::optional<TemporalMask> oracle;  // a synthetic sequence's motion truth (oracle.txt)
  std::string dataset_root;  // the dataset folder it was found in (absolute): records are relative
  // An unrectified stereo pair run in stereo: `sequence` reads its rectified copy, made here
  // (RectifyStereo). What the database records stays the recording's: its frames' images.
  std::string rectified_dir;
  std::vector<std::string> recorded_images;
};

// The folder beside the database for derived files: feature caches, masked views, worker config.
std::string WorkDir(const std::string& database);
// Where feature caches go unless told: WorkDir(database)/cache.
std::string DefaultCacheDir(const std::string& database);
// Removes a sequence's derived files (its work folder and feature caches), for --redo.
void RemoveDerivedFiles(const std::string& database, const std::string& sequence);

// Throws std::runtime_error naming the sequence's folder when the config cannot use it: no
// masks or ground truth, over 32 classes, not the config's sensor mode, fewer frames than k0/k1.
void CheckForConfig(const Sequence& sequence, const FarmConfig& config);

// Checks the sequence against the config (CheckForConfig), builds the feature
// cache into `cache_dir` (unless it is there) when the backend is orbvo (which decodes every
// image), or decodes every image otherwise (the masks were decoded by maskfarm check, which every
// job runs first). Throws std::runtime_error naming the file and the problem.
PreparedSequence Prepare(Sequence sequence, const FarmConfig& config, const std::string& cache_dir,
                         bool progress);

// The identity of a sequence's input: the bytes of every image, depth map, mask, label image and
// ground-truth file, the stamps, the calibration and the class names.
std::string DataHash(const Sequence& sequence);
// The same, with the files' digests remembered by their stat in `memo_dir` (FileDigests).
std::string DataHash(const Sequence& sequence, const std::string& memo_dir);

}  // namespace maskfarm
