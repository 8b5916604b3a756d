#include "aggregator/selection.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace maskfarm {

size_t SelectCandidate(const std::vector<double>& scores, const std::vector<int>& masked_frames,
                       const NoiseModel& noise) {
  if (scores.empty()) throw std::invalid_argument("no candidate to select from");
  if (scores.size() != masked_frames.size()) {
    throw std::invalid_argument("candidate scores and masked-frame counts differ in length");
  }
  const size_t best = static_cast<size_t>(
      std::max_element(scores.begin(), scores.end()) - scores.begin());
  const double tolerance = std::max(noise.sigma_r * std::abs(scores[best]), noise.sigma_a);
  size_t winner = best;
  for (size_t i = 0; i < scores.size(); ++i) {
    if (std::abs(scores[i] - scores[best]) > tolerance) continue;
    if (masked_frames[i] > masked_frames[winner] ||
        (masked_frames[i] == masked_frames[winner] && i < winner)) {
      winner = i;
    }
  }
  return winner;
}

std::vector<ClassSelection> SelectPerClass(const std::vector<Candidate>& candidates,
                                           const std::vector<double>& scores,
                                           const NoiseModel& noise) {
  if (candidates.size() != scores.size()) {
    throw std::invalid_argument("need one score per candidate: " +
                                std::to_string(candidates.size()) + " candidates, " +
                                std::to_string(scores.size()) + " scores");
  }
  std::map<int, std::vector<size_t>> by_class;
  for (size_t i = 0; i < candidates.size(); ++i) by_class[candidates[i].class_index].push_back(i);
  std::vector<ClassSelection> winners;
  for (const auto& [cls, members] : by_class) {
    std::vector<double> class_scores;
    std::vector<int> class_masked;
    for (size_t i : members) {
      class_scores.push_back(scores[i]);
      class_masked.push_back(candidates[i].masked_frames);
    }
    const size_t pick = members[SelectCandidate(class_scores, class_masked, noise)];
    winners.push_back({cls, pick, scores[pick]});
  }
  return winners;
}

TemporalMask ConcatenateLabel(const std::vector<Candidate>& candidates,
                            const std::vector<ClassSelection>& winners, int frames, int classes) {
  TemporalMask label(frames, classes);
  for (const ClassSelection& w : winners) {
    const Candidate& candidate = candidates.at(w.candidate);
    if (w.class_index < 0 || w.class_index >= classes ||
        static_cast<int>(candidate.column.size()) != frames) {
      throw std::invalid_argument("winner for class " + std::to_string(w.class_index) +
                                  " does not fit a " + std::to_string(frames) + "x" +
                                  std::to_string(classes) + " label");
    }
    for (int f = 0; f < frames; ++f) label.Set(f, w.class_index, candidate.column[static_cast<size_t>(f)]);
  }
  return label;
}

}  // namespace maskfarm
