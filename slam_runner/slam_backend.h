#pragma once
// The interface through which the farm runs a SLAM: one call per run, so that any SLAM, embedded
// or external, plugs in.

#include "core/run_result.h"
#include "core/temporal_mask.h"
#include "dataset/sequence.h"
#include "evaluation/trajectory.h"

#include <cstdint>
#include <string>

namespace maskfarm {

class SlamBackend {
 public:
  virtual ~SlamBackend() = default;
  virtual std::string Name() const = 0;
  // Runs the SLAM once over the sequence, applying the semantic masks of class c at frame f where
  // mask.At(f, c) is 1; `seed` drives its randomness (RANSAC), so the same (sequence, mask, seed)
  // gives the same run.
  virtual RunResult Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) = 0;
};

// The tracked frames' poses with the frames' stamps.
Trajectory RunTrajectory(const Sequence& sequence, const RunResult& run);

}  // namespace maskfarm
