// orbvo frames per second per core, RGB-D 640x480, with the shared feature cache (a run only
// selects, matches and estimates) and without it (the run also detects and describes every frame,
// as a SLAM that owns its front end does). Runs that track every frame and runs that lose
// tracking are reported apart: a lost frame costs almost nothing, so a run that loses tracking
// says little of the speed of one that does not (issue 24). Target: >= 2,000 frames/s/core on a
// fully tracked run with the cache. Each fully tracked run is run again right after it with the
// other setting of pnp.orbslam2_pose_optimization (ORB-SLAM2's PoseOptimization or orbvo's
// Gauss-Newton refinement), and the two are compared on the runs both track fully: a ratio measured
// in one invocation, as the machine's speed drifts between invocations by up to a tenth. The same
// is done for a cache of ORB-SLAM2's extractor (FeatureCacheOptions::extractor), whose build time
// is printed beside the pool's, and for OrbvoOptions::local_bundle_adjustment (the default's
// speed against that without it).
//   orbvo_bench [WORK_DIR]
#include "dataset/sequence_reader.h"
#include "orbvo/orbvo.h"
#include "synth/scenarios.h"
#include "synth/sequence_writer.h"

#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {

using namespace maskfarm;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

Sequence Scene(const std::string& work, const std::string& scenario) {
  const std::string dir = work + "/" + scenario;
  if (!std::filesystem::exists(dir + "/synth.json")) {
    synth::ScenarioOptions options;
    options.name = scenario;
    options.seed = 1;
    synth::WriteSequence(synth::BuildScenario(options), dir, synth::WriteOptions{true, std::nullopt});
  }
  return ReadSequence(dir);
}

struct Tally {
  long frames = 0, runs = 0;
  double seconds = 0.0;
  double Fps() const { return seconds > 0 ? static_cast<double>(frames) / seconds : 0.0; }
  void Add(int run_frames, double run_seconds) {
    frames += run_frames;
    seconds += run_seconds;
    ++runs;
  }
};

// A fully tracked default run and the same run another way, on the runs both track fully.
struct Pairing {
  Tally default_run, other_run;
  double Ratio() const { return default_run.Fps() > 0 ? other_run.Fps() / default_run.Fps() : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  const std::string work = argc > 1 ? argv[1] : (std::filesystem::temp_directory_path() / "maskfarm_orbvo_bench").string();
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  Tally tracked, lost, uncached;
  Pairing refinement, extractor, bundle_adjustment;  // the other refinement, cache, local BA
  double pool_build = 0, orbslam2_build = 0;
  int frames_built = 0;
  FeatureCacheOptions orbslam2_options;
  orbslam2_options.extractor = FeatureCacheOptions::Extractor::kOrbSlam2;
  OrbvoOptions other;
  other.pnp.orbslam2_pose_optimization = !other.pnp.orbslam2_pose_optimization;
  OrbvoOptions without_ba;
  without_ba.local_bundle_adjustment = false;
  for (const char* scenario : {"inversion", "late-mover-near", "late-mover"}) {
    const Sequence sequence = Scene(work, scenario);
    auto start = Clock::now();
    const FeatureCache cache = FeatureCache::Build(sequence, FeatureCacheOptions{});
    const double build = Seconds(start);
    start = Clock::now();
    const FeatureCache orbslam2_cache = FeatureCache::Build(sequence, orbslam2_options);
    pool_build += build;
    frames_built += sequence.Frames();
    orbslam2_build += Seconds(start);
    for (int all = 0; all <= 1; ++all) {
      const TemporalMask mask(sequence.Frames(), sequence.Classes(), static_cast<uint8_t>(all));
      for (uint64_t seed = 1; seed <= 3; ++seed) {
        start = Clock::now();
        const RunResult run = RunOrbvo(cache, sequence.calibration, mask, seed, OrbvoOptions{});
        const double seconds = Seconds(start);
        const bool whole = run.TrackedFrames() == sequence.Frames();
        (whole ? tracked : lost).Add(sequence.Frames(), seconds);
        // The same run without the cache: the cache's build is its front end.
        if (seed == 1) uncached.Add(sequence.Frames(), seconds + build);
        std::printf("  %-16s mask %-4s seed %llu: %3d/%d frames tracked, %.0f frames/s\n", scenario,
                    all ? "all" : "none", static_cast<unsigned long long>(seed), run.TrackedFrames(),
                    sequence.Frames(), sequence.Frames() / seconds);
        if (!whole) continue;
        // The same run right after with another cache or other options, timed beside it.
        auto pair_with = [&](const FeatureCache& other_cache, const OrbvoOptions& options,
                             Pairing& pairing) {
          const auto other_start = Clock::now();
          const RunResult other_run =
              RunOrbvo(other_cache, sequence.calibration, mask, seed, options);
          const double other_seconds = Seconds(other_start);
          if (other_run.TrackedFrames() != sequence.Frames()) return;
          pairing.default_run.Add(sequence.Frames(), seconds);
          pairing.other_run.Add(sequence.Frames(), other_seconds);
        };
        pair_with(orbslam2_cache, OrbvoOptions{}, extractor);
        pair_with(cache, without_ba, bundle_adjustment);
        pair_with(cache, other, refinement);
      }
    }
  }
  std::printf("orbvo RGB-D 640x480, one core, with the cache: fully tracked runs %.0f frames/s (%ld runs), "
              "runs that lose tracking %.0f frames/s (%ld runs); without the cache %.0f frames/s; "
              "target >= 2000 on fully tracked runs: %s\n",
              tracked.Fps(), tracked.runs, lost.Fps(), lost.runs, uncached.Fps(),
              tracked.Fps() >= 2000 ? "met" : "MISSED");
  const bool lm = other.pnp.orbslam2_pose_optimization;
  const Tally& with_lm = lm ? refinement.other_run : refinement.default_run;
  const Tally& without = lm ? refinement.default_run : refinement.other_run;
  std::printf("on the %ld fully tracked runs both settings track: ORB-SLAM2's PoseOptimization%s %.0f frames/s, "
              "Gauss-Newton%s %.0f: %.3f of its speed\n",
              with_lm.runs, lm ? "" : " (the default)", with_lm.Fps(), lm ? " (the default)" : "", without.Fps(),
              without.Fps() > 0 ? with_lm.Fps() / without.Fps() : 0.0);
  std::printf(
      "on the %ld fully tracked runs both caches track: orbvo's pool (the default) %.0f frames/s, "
      "ORB-SLAM2's extractor %.0f: %.3f of its speed; cache builds %.2f s and %.2f s for the %d "
      "frames\n",
      extractor.default_run.runs, extractor.default_run.Fps(), extractor.other_run.Fps(),
      extractor.Ratio(), pool_build, orbslam2_build, frames_built);
  // The ratio is the default's (with local BA) speed over that without it.
  std::printf("on the %ld fully tracked runs both track: without local BA %.0f frames/s, with it "
              "(the default) %.0f: %.3f of its speed\n",
              bundle_adjustment.default_run.runs, bundle_adjustment.other_run.Fps(),
              bundle_adjustment.default_run.Fps(),
              bundle_adjustment.other_run.Fps() > 0
                  ? bundle_adjustment.default_run.Fps() / bundle_adjustment.other_run.Fps()
                  : 0.0);
  return 0;
}
