#pragma once
// Pairing estimated poses with ground-truth poses.

#include <string>
#include <utility>
#include <vector>

namespace maskfarm {

enum class AssociationKind {
  kTum,      // TUM's associate.py / evaluate_ate.py: one to one, greedy, closest first
  kNearest,  // evo: each stamp of the shorter trajectory to its nearest in the longer one
  kIndex,    // by index (KITTI): pose i with pose i
};

AssociationKind ParseAssociationKind(const std::string& name);  // "tum", "nearest", "index"
std::string AssociationName(AssociationKind kind);
// The association windows: TUM's (evaluate_ate.py's and associate.py's default) and evo's.
inline constexpr double kTumMaxDt = 0.02;
inline constexpr double kNearestMaxDt = 0.01;
// kTumMaxDt for TUM (and by index), kNearestMaxDt for evo's nearest.
double DefaultMaxDt(AssociationKind kind);

// (index in reference, index in estimate), sorted by reference stamp.
using Matches = std::vector<std::pair<size_t, size_t>>;

// TUM: every pair with |t_ref - t_est| < max_dt is a candidate; candidates are taken in order of
// (|dt|, t_ref, t_est) and each stamp is used at most once.
Matches AssociateTum(const std::vector<double>& reference, const std::vector<double>& estimate,
                     double max_dt);

// evo's sync.associate_trajectories: each stamp of the shorter trajectory (the estimate when they
// are equally long) is paired with the nearest stamp of the other (the first one on a tie) when
// |dt| <= max_dt. A stamp of the longer trajectory may be used more than once.
Matches AssociateNearest(const std::vector<double>& reference, const std::vector<double>& estimate,
                         double max_dt);

// By index; throws std::invalid_argument when the lengths differ (evo refuses this too).
Matches AssociateByIndex(size_t reference_size, size_t estimate_size);

}  // namespace maskfarm
