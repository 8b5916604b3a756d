#include "orbvo/orb_matcher.h"

#include "orbvo/options.h"

#include <array>
#include <cmath>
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

void KeepConsistentRotations(const FrameFeatures& features, std::vector<Match>& matches, size_t from) {
  // ORB-SLAM2 declares 30 bins (HISTO_LENGTH) but divides by 30 degrees, so a rotation falls in
  // bins 0..12, and the two ends (under 15 and over 345 degrees) are not joined.
  constexpr int kBins = 30;
  constexpr float kBinDegrees = 30.0f;
  std::vector<int> bin(matches.size() - from);
  std::array<int, kBins> count{};
  for (size_t k = from; k < matches.size(); ++k) {
    float rotation = matches[k].point->AngleDegrees() - features.angle[matches[k].feature];
    if (rotation < 0) rotation += 360.0f;
    int b = static_cast<int>(std::round(rotation / kBinDegrees));
    if (b >= kBins) b = 0;
    bin[k - from] = b;
    ++count[static_cast<size_t>(b)];
  }
  // The three fullest bins, the first of equals first (ORB-SLAM2's ComputeThreeMaxima).
  std::array<int, 3> top = {-1, -1, -1};
  const auto size = [&](int b) { return b < 0 ? 0 : count[static_cast<size_t>(b)]; };
  for (int b = 0; b < kBins; ++b) {
    if (size(b) > size(top[0])) {
      top = {b, top[0], top[1]};
    } else if (size(b) > size(top[1])) {
      top = {top[0], b, top[1]};
    } else if (size(b) > size(top[2])) {
      top[2] = b;
    }
  }
  if (size(top[1]) < 0.1f * static_cast<float>(size(top[0]))) {
    top[1] = top[2] = -1;
  } else if (size(top[2]) < 0.1f * static_cast<float>(size(top[0]))) {
    top[2] = -1;
  }
  size_t kept = from;
  for (size_t k = from; k < matches.size(); ++k) {
    const int b = bin[k - from];
    if (b == top[0] || b == top[1] || b == top[2]) matches[kept++] = matches[k];
  }
  matches.resize(kept);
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
  const size_t from = matches.size();
  claims_.Collect(frame.selected, matches);
  if (options_.orientation_check) KeepConsistentRotations(*frame.features, matches, from);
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
  const size_t from = matches.size();
  claims_.Collect(frame.selected, matches);
  if (options_.orientation_check) KeepConsistentRotations(*frame.features, matches, from);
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
