#pragma once
// The grid of square cells over an image on which features are spread (the feature cache) and
// searched near a point (orbvo's projection matching).

#include <algorithm>

namespace maskfarm {

// Cells along an extent of `pixels` (the last one may be partial).
inline int GridCells(int pixels, int cell_size) { return (pixels + cell_size - 1) / cell_size; }

// The row-major index of the cell holding (x, y); points outside the image go to the border cell.
inline int GridCell(float x, float y, int cell_size, int cols, int rows) {
  const int cx = std::clamp(static_cast<int>(x) / cell_size, 0, cols - 1);
  const int cy = std::clamp(static_cast<int>(y) / cell_size, 0, rows - 1);
  return cy * cols + cx;
}

}  // namespace maskfarm
