#pragma once
// The farm's configuration: every parameter of an annotation (docs/farm.md). JSON, with the keys
// other tools set at top level; a key the farm does not know is an error.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

// An external SLAM driven as a black box: one process per run ("command"), or one per worker
// that is handed run after run ("server"; slam_runner/server_backend.h has the protocol).
struct CommandBackendConfig {
  // Placeholders: {sequence} the masked sequence view folder, {list} its frame list file
  // (rgb.txt, or the TUM association file for RGB-D), {output} the trajectory to write, {seed},
  // {workdir} a per-run scratch folder, {masks} a folder of the frames' masks: a command that
  // names it gets the original images and drops the features there itself (docs/farm.md).
  std::string command;
  std::string trajectory_format = "tum";  // or "kitti" (one pose per frame, in order)
  int mask_margin = 4;                    // dilation of semantic masks in the masked images, px
  // The view's list stamps run this many times faster than the recording (mapped back when the
  // trajectory is read), so that a SLAM example that sleeps to the stamps does not wait.
  double time_scale = 1.0;
  // The views hold the original images and a masks folder (<view>/masks/<image name>), for a SLAM
  // that drops features on masks itself: a server (which has no {masks}) says so here; a command
  // that names {masks} gets them without it.
  bool mask_files = false;
  bool MaskFiles() const { return mask_files || command.find("{masks}") != std::string::npos; }
};

struct FarmConfig {
  int samples = 200;  // q, temporal masks sampled per sequence
  int runs = 10;      // SLAM runs per mask (the paper: 10; 5 for KITTI)
  int k0 = 25;        // minimum run of "keep" frames
  int k1 = 25;        // minimum run of "mask" frames
  std::vector<double> thresholds;  // default 0.05, 0.10, ..., 0.95
  double sigma_a = 0.005;
  double sigma_r = 0.005;
  // "fixed": σ_a as given; "runs": σ_a at least as given, raised to two standard errors of the
  // difference of two masks' medians, as the sequence's sample runs spread (annotator/
  // sequence_noise.h). Empty: the backend's default, "fixed" for orbvo (its runs of one mask
  // spread by 0.000-0.008, measured), "runs" for the others (ORB-SLAM2's spread by 0.01-0.02).
  std::string noise;
  std::string Noise() const { return !noise.empty() ? noise : backend == "orbvo" ? "fixed" : "runs"; }
  std::optional<double> lambda;  // USM, 1/m; default 10, or 0.1 for KITTI
  uint64_t seed = 0;
  std::string backend = "orbvo";  // or "command" (a process per run), "server" (one per worker)
  CommandBackendConfig command;
  std::string mode;               // "rgbd", "stereo", "mono"; empty: the sequence's own
  double run_timeout = 600.0;     // seconds; a run taking longer is killed and scored as failed
  int retries = 1;                // re-tries of a run whose process crashed or hung
  int features = 1000;            // orbvo: features per frame
  std::string lost = "relocalize";  // orbvo's tracking-loss rule: "relocalize" (ORB-SLAM2's) or "reinit"
  // orbvo's front end: "pool" (its own) or "orbslam2" (ORB-SLAM2's extractor under each mask,
  // orbvo/feature_cache.h).
  std::string extractor = "pool";
  // Project threshold candidates onto E(l, k0, k1), so labels change no faster than the samples
  // do (docs/method.md); false: the paper's raw [R >= t] columns.
  bool label_min_runs = true;
  // More than this fraction of a stage's runs not ok (crashed, timed out, failed, error) stops the
  // sequence as failed instead of labelling it from what little ran.
  double max_failure_rate = 0.5;
  // Whether `not_ok` of `runs` are more than max_failure_rate allows: the farm stops a stage so,
  // and the benchmarks leave out a reference's sequence so.
  bool TooManyNotOk(size_t not_ok, size_t runs) const {
    return static_cast<double>(not_ok) > max_failure_rate * static_cast<double>(runs);
  }
  // Repetitions of the held-out evaluation (label, never, always, oracle, on seeds no other run
  // used); absent: `runs`.
  std::optional<int> eval_runs;
  // How the label is selected from the threshold candidates: "paper", each class on its own with
  // the others unmasked (Sec. 3.2); "joint", the classes one after another, strongest evidence
  // first, each with the winners before it applied (docs/method.md); "refined" (the default).
  std::string method = "refined";
  // "refined": "joint", then the refinement stage (docs/method.md), within this many SLAM runs;
  // absent: as many as the sampling stage's own runs (samples x runs).
  std::optional<int> refine_budget;
  // A config that plans more SLAM runs per sequence than this is refused, naming the count: a
  // typo (runs 1e5) should not start a job of years. Raise it to confirm. Not part of the hash:
  // raising it never invalidates a database.
  static constexpr long long kDefaultMaxPlannedRuns = 1000000;
  // orbvo's workers share the work of runs whose masks begin alike (orbvo/shared_prefixes.h).
  // Results are the same bit for bit either way, so it is not part of the hash; off is for
  // measuring what sharing saves.
  bool share_prefixes = true;
  long long max_planned_runs = kDefaultMaxPlannedRuns;
  int RefineBudget() const { return refine_budget.value_or(samples * runs); }
  long long PlannedRunsAtLeast() const;
  int EvalRuns() const { return eval_runs.value_or(runs); }

  FarmConfig();
  // Throws std::invalid_argument naming `source` and the key: unknown keys, wrong types,
  // impossible values (k0 < 1, samples < 2, runs < 1, thresholds outside [0, 1], ...).
  static FarmConfig FromJson(const nlohmann::json& json, const std::string& source);
  static FarmConfig FromFile(const std::string& path);
  nlohmann::json ToJson() const;
  void Check() const;
  // A digest of everything that changes the result (all of it: there is no cosmetic key), and for
  // the orbvo backend of orbvo's results version (kOrbvoResultsVersion unless given).
  std::string Hash() const;
  std::string Hash(int orbvo_results_version) const;
};

}  // namespace maskfarm
