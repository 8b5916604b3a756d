#include "orbvo/frame.h"

#include "orbvo/image_grid.h"

#include <cstring>

namespace maskfarm {

void FeatureGrid::Build(const FrameFeatures& frame, const std::vector<uint32_t>& selected, int width,
                        int height) {
  cols_ = GridCells(width, kCell);
  rows_ = GridCells(height, kCell);
  start_.assign(static_cast<size_t>(cols_ * rows_) + 1, 0);
  for (uint32_t i : selected) ++start_[static_cast<size_t>(CellOf(frame.x[i], frame.y[i])) + 1];
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  items_.resize(selected.size());
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (uint32_t i : selected) {
    GridFeature& g = items_[fill[static_cast<size_t>(CellOf(frame.x[i], frame.y[i]))]++];
    g.x = frame.x[i];
    g.y = frame.y[i];
    g.index = i;
    g.octave = frame.octave[i];
    std::memcpy(g.descriptor, frame.Descriptor(i), sizeof(g.descriptor));
  }
}

int FeatureGrid::CellOf(float x, float y) const { return GridCell(x, y, kCell, cols_, rows_); }

KeyframeFeature Frame::View(uint32_t i, bool mapped) const {
  KeyframeFeature v;
  v.pixel = {features->x[i], features->y[i]};
  std::memcpy(v.descriptor.data(), features->Descriptor(i), 32);
  v.octave = features->octave[i];
  v.depth = features->depth[i];
  v.mapped = mapped;
  return v;
}

std::vector<KeyframeFeature> Frame::Views(const std::vector<uint8_t>& mapped) const {
  std::vector<KeyframeFeature> views;
  for (uint32_t i : selected) views.push_back(View(i, mapped[i] != 0));
  return views;
}

}  // namespace maskfarm
