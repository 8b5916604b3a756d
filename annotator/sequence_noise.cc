#include "annotator/sequence_noise.h"

#include "core/statistics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace maskfarm {

namespace {

double StandardDeviation(const std::vector<double>& values) {
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double sum = 0.0;
  for (double v : values) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / static_cast<double>(values.size() - 1));
}

}  // namespace

MeasuredNoise MeasureNoise(const std::vector<RunRecord>& runs, int repetitions) {
  std::map<std::string, std::vector<double>> scores;
  for (const RunRecord& run : runs) {
    if (run.kind == RunKind::kSample) scores[run.item].push_back(run.score);
  }
  std::vector<double> spreads;
  for (const auto& [item, values] : scores) {
    if (values.size() >= 2) spreads.push_back(StandardDeviation(values));
  }
  MeasuredNoise noise;
  noise.samples = static_cast<int>(spreads.size());
  if (spreads.empty()) return noise;
  noise.run_spread = Median(spreads);
  noise.sigma_a = 2.0 * std::sqrt(2.0) * 1.2533 * noise.run_spread / std::sqrt(static_cast<double>(repetitions));
  return noise;
}

NoiseModel SequenceNoise(const FarmConfig& config, const MeasuredNoise& measured) {
  NoiseModel noise{config.sigma_a, config.sigma_r};
  if (config.Noise() == "runs") noise.sigma_a = std::max(noise.sigma_a, measured.sigma_a);
  return noise;
}

NoiseModel SequenceNoise(const FarmConfig& config, const SequenceState& state) {
  return SequenceNoise(config, MeasureNoise(state.runs, config.runs));
}

}  // namespace maskfarm
