#pragma once
// Which camera data a SLAM run uses.

#include "core/enum_names.h"

namespace maskfarm {

enum class SensorMode { kRgbd, kStereo, kMono };

inline constexpr EnumName<SensorMode> kSensorModeNames[] = {
    {SensorMode::kRgbd, "rgbd"}, {SensorMode::kStereo, "stereo"}, {SensorMode::kMono, "mono"}};

inline std::string SensorModeName(SensorMode mode) { return NameOf(kSensorModeNames, mode); }
// Throws std::invalid_argument "unknown mode 'x' (rgbd, stereo or mono)".
inline SensorMode ParseSensorMode(const std::string& name) {
  return ParseName(kSensorModeNames, name, "mode");
}

}  // namespace maskfarm
