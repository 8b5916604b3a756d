#pragma once
// Matching the frame's features to map points and to other views (ORB-SLAM2's ORBmatcher): the
// projection searches of tracking, the descriptor searches that stand in for bag-of-words
// matching, and the two-view matching of monocular initialisation and triangulation. Each search
// lets a feature keep only the point that matched it best (ORB-SLAM2's check of a feature's
// existing match). Departs: the rotation-consistency histogram (checkOrientation) is an option, and
// there is no vocabulary: a search by descriptor compares with every selected feature.

#include "orbvo/camera.h"
#include "orbvo/frame.h"
#include "orbvo/hamming.h"
#include "orbvo/local_map.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

namespace maskfarm {

struct OrbvoOptions;

constexpr int kOrbThHigh = 100, kOrbThLow = 50;  // ORB-SLAM2's ORBmatcher bounds (of 256 bits)

struct Match {
  MapPoint* point;
  uint32_t feature;  // index into the frame's pool
  bool in_newest;    // the point belongs to the newest keyframe
};

// Per feature of the frame's pool, the map point that matched it best in one search.
class FeatureClaims {
 public:
  void Clear(uint32_t features);
  // A feature keeps the map point that matched it best.
  void Claim(const BestTwoMatches& match, MapPoint& point, bool in_newest);
  // Appends the claimed (feature, point) pairs to `matches`, in the order of `selected`.
  void Collect(const std::vector<uint32_t>& selected, std::vector<Match>& matches) const;

 private:
  std::vector<int> best_distance_;
  std::vector<MapPoint*> best_point_;
  std::vector<uint8_t> best_newest_;
};

// The best two descriptor matches among the frame's selected features within `radius` pixels of
// `uv` and at most a pyramid level from `octave`, leaving out those `skip` rejects (the grid
// search of ORB-SLAM2's Frame::GetFeaturesInArea with its level bounds). The frame's grid must be
// built.
//
// In two passes: the features of the cells a window touches are sifted without a branch on each
// (most are outside the circle or the levels, and branching on each was mispredicted more than it
// saved), then the candidates' distances are offered in the same order, so the result is that of
// one pass over the candidates.
template <typename Skip>
BestTwoMatches SearchInArea(const Frame& frame, const Eigen::Vector2d& uv, double radius, int octave,
                            const uint8_t* descriptor, Skip skip) {
  constexpr int kBuffer = 64;
  const GridFeature* candidates[kBuffer];
  int count = 0;
  BestTwoMatches match;
  const auto offer = [&] {
    for (int k = 0; k < count; ++k) {
      match.Offer(HammingDistance(descriptor, candidates[k]->descriptor), candidates[k]->index, candidates[k]->octave);
    }
    count = 0;
  };
  const double r2 = radius * radius;
  frame.grid.ForEachNear(uv.x(), uv.y(), radius, [&](const GridFeature& g) {
    const double dx = g.x - uv.x(), dy = g.y - uv.y();
    candidates[count] = &g;
    count += (static_cast<unsigned>(g.octave - octave + 1) <= 2u) & (dx * dx + dy * dy <= r2) & !skip(g.index);
    if (count == kBuffer) offer();
  });
  offer();
  return match;
}

// ORB-SLAM2's checkOrientation over matches[from..]: the rotation from each point's last view to
// its feature, binned as ORB-SLAM2 bins it (round(degrees / 30)), and only the matches in the three
// fullest bins kept, the second and third when they hold a tenth of the first's (ComputeThreeMaxima).
void KeepConsistentRotations(const FrameFeatures& features, std::vector<Match>& matches, size_t from);

// A pair (index into a view, pool index of the frame's feature).
using ViewMatch = std::pair<size_t, uint32_t>;

class OrbMatcher {
 public:
  OrbMatcher(const CameraModel& camera, const OrbvoOptions& options) : camera_(camera), options_(options) {}

  // ORB-SLAM2's SearchByProjection(Frame, local map points) of SearchLocalPoints: the local map
  // projected with `guess`, each point to the closest descriptor within match_radius *
  // radius_factor pixels (times its level's scale), with the Hamming bound and ratio test of the
  // options. Leaves out the points and features the first tracking stage matched this frame
  // (`first_stage_feature`: per pool feature, the frame whose first stage matched it).
  void SearchLocalPoints(const Frame& frame, LocalMap& map, const Eigen::Isometry3d& guess, double radius_factor,
                         const std::vector<int>& first_stage_feature, std::vector<Match>& matches);

  // ORB-SLAM2's SearchByProjection(CurrentFrame, LastFrame): the last frame's points projected
  // with `guess`, the best descriptor within the window, at most a level away, Hamming <= 100, no
  // ratio test.
  void SearchByProjection(const Frame& frame, const std::vector<MapPoint*>& points, const Eigen::Isometry3d& guess,
                          double radius, std::vector<Match>& matches);

  // By descriptor alone, against every selected feature: the local map's points last seen by
  // keyframe `seen_since` or newer, each accepted under Hamming <= 50 and `ratio`. The stand-in
  // for ORB-SLAM2's SearchByBoW (TrackReferenceKeyFrame, Relocalization).
  void SearchByDescriptor(const Frame& frame, LocalMap& map, int seen_since, double ratio,
                          std::vector<Match>& matches);

  // Brute-force descriptor matches from a keyframe's `view` to the frame's selected features
  // (Hamming <= 50, ratio 0.8), leaving out the view's mapped features and the frame's features
  // that `skip` flags (ORB-SLAM2's SearchForInitialization and SearchForTriangulation, which
  // search a window or an epipolar band where this searches the whole frame).
  std::vector<ViewMatch> SearchByDescriptor(const Frame& frame, const std::vector<KeyframeFeature>& view,
                                            const std::vector<uint8_t>* skip) const;

 private:
  const CameraModel& camera_;
  const OrbvoOptions& options_;
  FeatureClaims claims_;
};

}  // namespace maskfarm
