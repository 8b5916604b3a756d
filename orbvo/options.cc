#include "orbvo/options.h"

#include "core/enum_names.h"

#include <stdexcept>

namespace maskfarm {

namespace {

constexpr EnumName<OrbvoOptions::LostRule> kLostRuleNames[] = {
    {OrbvoOptions::LostRule::kRelocalize, "relocalize"}, {OrbvoOptions::LostRule::kReinit, "reinit"}};

}  // namespace

OrbvoOptions::LostRule ParseLostRule(const std::string& name) { return ParseName(kLostRuleNames, name, "lost rule"); }
std::string LostRuleName(OrbvoOptions::LostRule rule) { return NameOf(kLostRuleNames, rule); }

void OrbvoOptions::Check() const {
  if (reset_max_keyframes < 0) throw std::invalid_argument("orbvo reset_max_keyframes must be >= 0");
  if (reset_restart_frames < -1) throw std::invalid_argument("orbvo reset_restart_frames must be >= -1");
  if (features < 50) throw std::invalid_argument("orbvo features must be >= 50");
  if (min_init_keypoints < 0 || min_init_keypoints_stereo < 0) {
    throw std::invalid_argument("orbvo min_init_keypoints must be >= 0");
  }
  if (min_tracking_inliers < 6) throw std::invalid_argument("orbvo min_tracking_inliers must be >= 6");
  if (local_keyframes < 1) throw std::invalid_argument("orbvo local_keyframes must be >= 1");
  if (remember_keyframes < 0) throw std::invalid_argument("orbvo remember_keyframes must be >= 0");
  if (th_depth < 0) throw std::invalid_argument("orbvo th_depth must be >= 0");
  if (!(match_radius > 0)) throw std::invalid_argument("orbvo match_radius must be > 0");
  if (!(match_ratio > 0 && match_ratio <= 1)) throw std::invalid_argument("orbvo match_ratio must be in (0, 1]");
  if (!(first_stage_tolerance > 0)) throw std::invalid_argument("orbvo first_stage_tolerance must be > 0");
}

bool OrbvoOptions::LocalBundleAdjustment(SensorMode mode) const {
  if (mode == SensorMode::kRgbd) return local_bundle_adjustment;
  return mode == SensorMode::kStereo && local_bundle_adjustment_stereo;
}

}  // namespace maskfarm
