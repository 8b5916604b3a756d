#include "orbvo/camera.h"

#include "dataset/sequence.h"
#include "orbvo/feature_cache.h"

#include <cmath>
#include <limits>

namespace maskfarm {

CameraModel CameraModel::Of(const Calibration& calibration, const FeatureCache& cache, double th_depth) {
  CameraModel camera;
  camera.pinhole = {calibration.fx, calibration.fy, calibration.cx, calibration.cy};
  camera.width = calibration.width;
  camera.height = calibration.height;
  for (int l = 0; l < 16; ++l) {
    camera.scale2[l] = std::pow(cache.ScaleFactor(), 2 * l);
    camera.scale[l] = std::sqrt(camera.scale2[l]);
    camera.information[l] = 1.0 / camera.scale2[l];
    camera.sqrt_information[l] = std::sqrt(camera.information[l]);
  }
  // A real stereo rig's baseline; for RGB-D a virtual one of 8 cm, as ORB-SLAM2's Kinect settings.
  camera.bf = calibration.fx * (cache.Mode() == SensorMode::kStereo && calibration.baseline > 0
                                    ? calibration.baseline
                                    : 0.08);
  camera.close_depth = th_depth > 0 ? th_depth * camera.bf / camera.pinhole.fx
                                    : std::numeric_limits<double>::infinity();
  return camera;
}

}  // namespace maskfarm
