#pragma once
// The frame being tracked (ORB-SLAM2's Frame): the features the temporal mask leaves it, chosen
// from the sequence's feature cache, and the grid that finds them near a pixel
// (Frame::AssignFeaturesToGrid, Frame::GetFeaturesInArea). Departs: nothing is extracted here (the
// cache did it once for every run), and the grid holds only the selected features.

#include "orbvo/camera.h"
#include "orbvo/feature_cache.h"
#include "orbvo/keyframe.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace maskfarm {

// A selected feature as the grid holds it: where it is, its level and its descriptor beside its
// pool index, so a search reads one contiguous cell instead of four pool arrays per candidate.
struct GridFeature {
  float x, y;
  uint32_t index;  // into the frame's pool
  int octave;
  uint8_t descriptor[32];
};

// The selected features of the current frame, indexed on a coarse grid for projection search.
class FeatureGrid {
 public:
  static constexpr int kCell = 16;

  void Build(const FrameFeatures& frame, const std::vector<uint32_t>& selected, int width, int height);

  // Calls visit(feature) for every feature in the cells that a square of `radius` around (x, y)
  // touches.
  template <typename Visit>
  void ForEachNear(double x, double y, double radius, Visit visit) const {
    const int x0 = std::max(0, static_cast<int>((x - radius) / kCell));
    const int x1 = std::min(cols_ - 1, static_cast<int>((x + radius) / kCell));
    const int y0 = std::max(0, static_cast<int>((y - radius) / kCell));
    const int y1 = std::min(rows_ - 1, static_cast<int>((y + radius) / kCell));
    if (x0 > x1) return;  // the square is beside the image
    for (int cy = y0; cy <= y1; ++cy) {
      // The cells of a row are contiguous: one range from the first to the last.
      const size_t row = static_cast<size_t>(cy * cols_);
      for (uint32_t k = start_[row + static_cast<size_t>(x0)]; k < start_[row + static_cast<size_t>(x1) + 1]; ++k) {
        visit(items_[k]);
      }
    }
  }

 private:
  int CellOf(float x, float y) const;
  int cols_ = 0, rows_ = 0;
  std::vector<uint32_t> start_;
  std::vector<GridFeature> items_;
};

struct Frame {
  int id = 0;                             // the sequence frame
  const FrameFeatures* features = nullptr;  // its whole pool
  std::vector<uint32_t> selected;         // pool indices the run uses
  uint32_t applied_classes = 0;           // the classes masked on it
  FeatureGrid grid;                       // the selected ones, once AssignFeaturesToGrid ran

  void AssignFeaturesToGrid(const CameraModel& camera) {
    grid.Build(*features, selected, camera.width, camera.height);
  }
  // Feature i in camera coordinates from its depth (ORB-SLAM2's UnprojectStereo, which gives world
  // coordinates).
  Eigen::Vector3d Unproject(uint32_t i, const CameraModel& camera) const {
    return camera.Unproject(features->x[i], features->y[i], features->depth[i]);
  }
  // Feature i as a keyframe keeps it.
  KeyframeFeature View(uint32_t i, bool mapped) const;
  // Every selected feature so, flagged mapped where `mapped` (per pool feature) is set.
  std::vector<KeyframeFeature> Views(const std::vector<uint8_t>& mapped) const;
};

}  // namespace maskfarm
