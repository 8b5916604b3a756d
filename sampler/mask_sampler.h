#pragma once
// Exactly uniform sampling of temporal masks from E(l, k0, k1)^p.

#include "sampler/random.h"
#include "sampler/sample_space.h"
#include "core/temporal_mask.h"

#include <cstdint>
#include <string>
#include <vector>

namespace maskfarm {

struct SamplerOptions {
  SampleSpaceOptions space;
  int classes = 1;     // p
  uint64_t seed = 0;

  void Check() const;  // throws std::invalid_argument
};

class MaskSampler {
 public:
  // Builds the count tables once; every sample reuses them.
  explicit MaskSampler(const SamplerOptions& options);

  const SampleSpace& Space() const { return space_; }

  // One column drawn uniformly from E: a single uniform integer below |E| is decoded run by run,
  // the residual of each run choice being uniform over the completions that follow it.
  void SampleColumn(Rng& rng, uint8_t* out) const;

  // Sample `index` of `sequence`: the same (seed, sequence, index) gives the same mask anywhere.
  TemporalMask Sample(const std::string& sequence, uint64_t index) const;

  // Samples first, first+1, ..., first+count-1, in parallel; the result does not depend on the
  // number of threads.
  std::vector<TemporalMask> SampleRange(const std::string& sequence, uint64_t first,
                                        uint64_t count) const;

 private:
  SamplerOptions options_;
  SampleSpace space_;
};

}  // namespace maskfarm
