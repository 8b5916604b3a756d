#include "orbvo/orb_matcher.h"

#include "orbvo/options.h"

#include <optional>

namespace maskfarm {

void FeatureClaims::Clear(uint32_t features) {
  best_distance_.assign(features, 256);
  best_point_.assign(features, nullptr);
  best_newest_.assign(features, 0);
}

void FeatureClaims::Claim(const BestTwoMatches& match, MapPoint& point, bool in_newest) {
  if (match.best >= best_distance_[match.index]) return;
  best_distance_[match.index] = match.best;
  best_point_[match.index] = &point;
  best_newest_[match.index] = in_newest;
}

void FeatureClaims::Collect(const std::vector<uint32_t>& selected, std::vector<Match>& matches) const {
  for (uint32_t i : selected) {
    if (best_point_[i]) matches.push_back({best_point_[i], i, best_newest_[i] != 0});
  }
}

void OrbMatcher::SearchLocalPoints(const Frame& frame, LocalMap& map, const Eigen::Isometry3d& guess,
                                   double radius_factor, const std::vector<int>& first_stage_feature,
                                   std::vector<Match>& matches) {
  claims_.Clear(frame.features->count);
  const Keyframe* newest = &map.Newest();
  const auto taken = [&](uint32_t i) { return first_stage_feature[i] == frame.id; };
  for (Keyframe& keyframe : map.Keyframes()) {
    for (MapPoint& point : keyframe.points) {
      if (point.matched_frame == frame.id) continue;
      const std::optional<Eigen::Vector2d> uv = camera_.ProjectIntoImage(guess, point.position);
      if (!uv) continue;
      const double radius = options_.match_radius * radius_factor * camera_.scale[point.octave];
      const BestTwoMatches match = SearchInArea(frame, *uv, radius, point.octave, point.descriptor.data(), taken);
      const bool accepted =
          options_.ratio_same_level
              ? match.AcceptAgainstSameLevel(options_.max_descriptor_distance, options_.match_ratio)
              : match.Accept(options_.max_descriptor_distance, options_.match_ratio);
      if (accepted) claims_.Claim(match, point, &keyframe == newest);
    }
  }
  claims_.Collect(frame.selected, matches);
}

void OrbMatcher::SearchByProjection(const Frame& frame, const std::vector<MapPoint*>& points,
                                    const Eigen::Isometry3d& guess, double radius, std::vector<Match>& matches) {
  claims_.Clear(frame.features->count);
  for (MapPoint* point : points) {
    const std::optional<Eigen::Vector2d> uv = camera_.ProjectIntoImage(guess, point->position);
    if (!uv) continue;
    const double level_radius = radius * camera_.scale[point->octave];
    const BestTwoMatches match = SearchInArea(frame, *uv, level_radius, point->octave, point->descriptor.data(),
                                              [](uint32_t) { return false; });
    if (match.best <= kOrbThHigh) claims_.Claim(match, *point, false);
  }
  claims_.Collect(frame.selected, matches);
}

void OrbMatcher::SearchByDescriptor(const Frame& frame, LocalMap& map, int seen_since, double ratio,
                                    std::vector<Match>& matches) {
  claims_.Clear(frame.features->count);
  const Keyframe* newest = &map.Newest();
  for (Keyframe& keyframe : map.Keyframes()) {
    for (MapPoint& point : keyframe.points) {
      if (point.last_seen < seen_since) continue;
      BestTwoMatches match;
      for (uint32_t i : frame.selected) {
        match.Offer(HammingDistance(point.descriptor.data(), frame.features->Descriptor(i)), i);
      }
      if (match.Accept(kOrbThLow, ratio)) claims_.Claim(match, point, &keyframe == newest);
    }
  }
  claims_.Collect(frame.selected, matches);
}

std::vector<ViewMatch> OrbMatcher::SearchByDescriptor(const Frame& frame, const std::vector<KeyframeFeature>& view,
                                                      const std::vector<uint8_t>* skip) const {
  const FrameFeatures& f = *frame.features;
  std::vector<int> taken(f.count, -1);
  std::vector<int> distance(f.count, 256);
  for (size_t v = 0; v < view.size(); ++v) {
    if (view[v].mapped) continue;
    BestTwoMatches match;
    for (uint32_t i : frame.selected) {
      if (!(skip && (*skip)[i])) match.Offer(HammingDistance(view[v].descriptor.data(), f.Descriptor(i)), i);
    }
    if (!match.Accept(kOrbThLow, 0.8) || match.best >= distance[match.index]) continue;
    distance[match.index] = match.best;
    taken[match.index] = static_cast<int>(v);
  }
  std::vector<ViewMatch> pairs;
  for (uint32_t i : frame.selected) {
    if (taken[i] >= 0) pairs.emplace_back(static_cast<size_t>(taken[i]), i);
  }
  return pairs;
}

}  // namespace maskfarm
