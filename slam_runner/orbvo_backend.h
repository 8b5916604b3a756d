#pragma once
// The embedded backend: orbvo (orbvo/orbvo.h) in the farm's worker process.

#include "orbvo/feature_cache.h"
#include "orbvo/options.h"
#include "orbvo/shared_prefixes.h"
#include "slam_runner/slam_backend.h"

#include <map>
#include <memory>
#include <optional>
#include <string>

namespace maskfarm {

// Builds (or loads) a sequence's feature cache once, then every run only selects, matches and
// estimates. With `sharing`, runs of a sequence share their work (orbvo/shared_prefixes.h): the
// farm's workers, which get runs in the order that shares the most (annotator/run_order.h).
class OrbvoBackend : public SlamBackend {
 public:
  OrbvoBackend(OrbvoOptions options, FeatureCacheOptions cache_options,
               std::optional<SharedPrefixOptions> sharing = std::nullopt)
      : options_(options), cache_options_(cache_options), sharing_(sharing) {}

  std::string Name() const override { return "orbvo"; }
  RunResult Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) override;

  // Uses an existing cache for `sequence` (e.g. a file mapped by every worker).
  void SetCache(const Sequence& sequence, std::shared_ptr<const FeatureCache> cache);
  std::shared_ptr<const FeatureCache> Cache(const Sequence& sequence);

 private:
  OrbvoOptions options_;
  FeatureCacheOptions cache_options_;
  std::optional<SharedPrefixOptions> sharing_;
  std::map<std::string, std::shared_ptr<const FeatureCache>> caches_;  // by sequence root
  std::map<std::string, std::unique_ptr<SharedPrefixRuns>> shared_;    // by sequence root, over caches_
};

}  // namespace maskfarm
