#pragma once
// What an external SLAM sees of a masked run: a sequence view whose frames are the original images
// or, where the temporal mask applies classes, images with those classes' pixels filled so that no
// feature is found there. Masked images are rendered once per (frame, class combination) and
// cached; a run's view is only list files (or symlinks, for layouts with fixed file names).

#include "dataset/sequence.h"
#include "slam_runner/slam_backend.h"

#include <string>

namespace maskfarm {

struct MaskedViewOptions {
  std::string cache_dir;  // masked images: <cache_dir>/<combination>/<frame stem>.png
  int mask_margin = 4;    // dilation, pixels
  double time_scale = 1;  // the lists' stamps run this many times faster (ViewClock)
  // For a SLAM that takes masks (the command's {masks}): the view holds the original images and
  // a folder of masks, one per frame where an applied class is present, named as the view's
  // image; the SLAM drops the features there. false: the classes' pixels are filled in the images.
  bool mask_files = false;
};

// The stamps of a view's lists: the recording's, compressed `scale` times about the first frame's
// stamp, so that an example program that sleeps from stamp to stamp (ORB-SLAM2's do) sleeps that
// much less. Stamps written back by the SLAM are mapped back with Original.
struct ViewClock {
  double origin = 0;  // the first frame's stamp: unchanged
  double scale = 1;
  double View(double stamp) const { return origin + (stamp - origin) / scale; }
  double Original(double view_stamp) const { return origin + (view_stamp - origin) * scale; }
};

// The masked image of `frame` with the classes of bit set `classes` applied (rendered on first
// use, written atomically, so concurrent workers can share the cache). Returns its path, or the
// original image's when no applied class is present in the frame.
std::string MaskedImage(const Sequence& sequence, int frame, uint32_t classes,
                        const MaskedViewOptions& options);

// The mask itself: an 8-bit PNG, 255 on the applied classes' pixels dilated by mask_margin, 0
// elsewhere (cached as MaskedImage is). Empty when no applied class is present in the frame.
std::string MaskFile(const Sequence& sequence, int frame, uint32_t classes, const MaskedViewOptions& options);

struct SequenceView {
  std::string directory;  // a sequence folder maskfarm (and ORB-SLAM2's examples) can read
  std::string list;       // rgb.txt; the TUM association file for RGB-D; times.txt for KITTI
  std::string masks;      // with mask_files: the masks folder (directory/masks); else empty
  ViewClock clock;        // of the lists' stamps
};

// Writes the view of one run into `directory` (created).
SequenceView WriteSequenceView(const Sequence& sequence, const TemporalMask& mask,
                               SensorMode mode, const std::string& directory,
                               const MaskedViewOptions& options);

}  // namespace maskfarm
