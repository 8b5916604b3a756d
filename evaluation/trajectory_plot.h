#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace maskfarm {

struct PlotSeries {
  std::string label;
  std::vector<Eigen::Vector3d> positions;
  Eigen::Vector3i bgr;  // colour
};

// A top view (PNG) of trajectories: positions are projected onto the plane of the two largest
// principal directions of the first series (the ground plane for a vehicle, the main plane of
// motion for a hand-held camera), drawn at one scale with a metric grid. Throws
// std::runtime_error naming the file when it cannot be written.
void WriteTopViewPng(const std::string& path, const std::vector<PlotSeries>& series,
                     const std::string& title);

}  // namespace maskfarm
