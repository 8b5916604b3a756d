#include "slam_runner/orbvo_backend.h"

#include "orbvo/orbvo.h"

namespace maskfarm {

void OrbvoBackend::SetCache(const Sequence& sequence, std::shared_ptr<const FeatureCache> cache) {
  caches_[sequence.root] = std::move(cache);
  shared_.erase(sequence.root);  // its snapshots refer to the cache replaced
}

std::shared_ptr<const FeatureCache> OrbvoBackend::Cache(const Sequence& sequence) {
  auto& cache = caches_[sequence.root];
  if (!cache) cache = std::make_shared<const FeatureCache>(FeatureCache::Build(sequence, cache_options_));
  return cache;
}

RunResult OrbvoBackend::Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) {
  if (!sharing_) return RunOrbvo(*Cache(sequence), sequence.calibration, mask, seed, options_);
  auto& shared = shared_[sequence.root];
  if (!shared) shared = std::make_unique<SharedPrefixRuns>(*Cache(sequence), sequence.calibration, options_, *sharing_);
  return shared->Run(mask, seed);
}

}  // namespace maskfarm
