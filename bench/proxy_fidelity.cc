// Does orbvo rank temporal masks as real ORB-SLAM2 does? On the sequences of
// ../shared/refdata/orbslam2_scores (rendered here with `maskfarm synth`, checked against the
// frames ORB-SLAM2 ran on), orbvo runs every mask ORB-SLAM2 ran (never, always, the oracle and 16
// samples) with seeds 1-3 (or N to N+2 with --seed N: the spread of rho between seed triples
// is the benchmark's own noise; --runs R: R runs per mask, seeds N to N+R-1, as the farm's runs
// per mask), and this prints per sequence:
//   - Spearman's rho between the two SLAMs' median USM over the masks (average ranks for ties;
//     "-" for a sequence of one mask, which the medians leave out);
//   - the regret of orbvo's best mask: ORB-SLAM2's median USM of its own best mask minus that of
//     the mask orbvo scores best (ties: the one masking more frames, as the farm's labels);
//   - never / always / oracle for both;
//   - on how many masks the two median tracking rates agree within 0.02, and the total per half.
// Targets (issue: orbvo as a stand-in for ORB-SLAM2): median rho >= 0.9, regret <= 0.02 on every
// sequence. Arguments, in any order: [--masks] [--lost relocalize|reinit] [--keyframes N]
// [--remember N] [--th-depth N] [--features N] [--init N] [--init-keypoints N] [--init-keypoints-stereo N]
// [--restart N] [--far 0|1] [--ref-obs 0|1] [--ref-obs-stereo 0|1] [--close-count 0|1]
// [--two-stage 0|1] [--orientation 0|1] [--stereo-window X] [--lm 0|1] [--hamming N] [--ratio X]
// [--same-level 0|1] [--radius X] [--local-ba 0|1] [--local-ba-stereo 0|1]
// (orbvo) [--extractor pool|orbslam2] [--pool N] [--cell N] [--levels N] [--margin N] (its
// feature cache) [--seed N] [--runs R], then
// [maskfarm binary] [scores.jsonl].
// --trajectories DIR: each orbvo run's poses frame by frame (bench/run_frames.h), and beside them
// what its tracking decided on (<mask>-<seed>.trace, the adapter's trace's first twelve columns).
// --against OTHER.jsonl: no orbvo; the second file's scores of the same masks in its place
// (two ways of running ORB-SLAM2, say: bench/orbslam2_scores.cc); a sequence it lacks masks of is
// left out. Against a file of ORB-SLAM2's runs with other seeds (orbslam2_scores --seed 4) it
// gives what a stand-in ranking exactly as ORB-SLAM2 does, with as many runs, would score: the
// benchmark's ceiling.
// A sequence in which more than half of a file's runs did not end ok (crashed, failed, timeout) is
// left out with its count, as the farm's default max_failure_rate stops it: its zeros would rank
// as scores.
// --more-runs FILE: the reference is the scores file's runs pooled with FILE's runs of the same
// masks (medians over 6 runs with two files of 3, say), which narrows the reference's own noise; a
// mask FILE lacks keeps the reference's runs alone, and what FILE holds beyond the reference's
// masks is not read.
// --validation SEEDS (comma-separated): the sequences of those scene seeds are the validation
// half, the others the tuning half; both halves are reported apart (bench/orbslam2_references.sh).
// --mode rgbd|mono|stereo: the sensor the references were made with; the sequences are rendered so
// and orbvo runs so (mono is scored with Sim(3) alignment, as the farm scores it).
// Each sequence's line also gives the reference's run-vs-run rho (its runs 1, 2, 3 ranked against
// one another, min-max over the pairs): how much one run of ORB-SLAM2 agrees with another. A
// median of 3 runs is steadier than one run, so this is not the ceiling; --against is.
#include "annotator/farm_config.h"
#include "annotator/run_scoring.h"
#include "bench/run_frames.h"
#include "core/sensor_mode.h"
#include "core/statistics.h"
#include "core/temporal_mask.h"
#include "dataset/sequence_reader.h"
#include "orbvo/orbvo.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <map>
#include <optional>
#include <sstream>
#include <set>
#include <numeric>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace maskfarm;

namespace {

// One SLAM's runs of a mask, each figure the median over the runs (ATE -1 when nothing was tracked).
struct RunMedians {
  double usm = 0, tracking_rate = 0, ate = 0;
};

// Medians of the runs' figures, collected run by run.
class RunFigures {
 public:
  void Add(double usm, double tracking_rate, double ate) {
    usm_.push_back(usm), tracking_rate_.push_back(tracking_rate), ate_.push_back(ate);
  }
  RunMedians Medians() const { return {Median(usm_), Median(tracking_rate_), Median(ate_)}; }

 private:
  std::vector<double> usm_, tracking_rate_, ate_;
};

struct MaskScores {
  std::string name, mask;
  RunMedians orbslam2, orbvo;
  std::vector<double> orbslam2_runs;  // each run's USM, in the files' order
};

// The median figures of every (sequence, mask) of the first scores file (the shared format), with
// the runs the other files hold of the same masks pooled in (the same mask under the same name, or
// an error), so that a second file of other seeds makes a reference of more runs.
// A sequence in which more than max_failure_rate of one file's runs are not ok is left out, and
// `left_out` says why.
std::map<std::string, std::vector<MaskScores>> ReadScores(const std::vector<std::string>& paths,
                                                          std::map<std::string, std::string>& left_out) {
  struct Runs {
    std::string mask;
    RunFigures figures;
    std::vector<double> usms;
  };
  std::map<std::string, std::vector<std::pair<std::string, Runs>>> read;  // in the first file's order
  for (const std::string& path : paths) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot read the scores");
    const bool first = &path == &paths.front();
    std::map<std::string, std::pair<int, int>> not_ok;  // per sequence: runs not ok, runs
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      const auto j = nlohmann::json::parse(line);
      if (!first && !read.count(j.at("sequence"))) continue;  // the first file says what is compared
      auto& masks = read[j.at("sequence")];
      const std::string name = j.at("mask_name"), mask = j.at("mask");
      auto it = std::find_if(masks.begin(), masks.end(), [&](const auto& m) { return m.first == name; });
      if (it == masks.end()) {
        if (!first) continue;
        it = masks.insert(masks.end(), {name, Runs{mask, {}, {}}});
      }
      if (it->second.mask != mask) {
        throw std::runtime_error(path + ": " + j.at("sequence").get<std::string>() + " " + name +
                                 " is another mask than in the files before");
      }
      for (const auto& run : j.at("runs")) {
        auto& [failed, runs] = not_ok[j.at("sequence")];
        ++runs;
        if (run.value("status", "ok") != "ok") ++failed;
        it->second.figures.Add(run.at("usm").get<double>(), run.at("tracking_rate").get<double>(),
                               run.at("ate_rmse").is_null() ? -1.0 : run.at("ate_rmse").get<double>());
        it->second.usms.push_back(run.at("usm").get<double>());
      }
    }
    // A crashed run scores 0, as the farm scores it; but where most of a sequence's runs did not
    // end ok, its zeros are no ranking, and the sequence is left out, as the farm's
    // max_failure_rate (its default) stops it.
    const FarmConfig defaults;
    for (const auto& [sequence, counts] : not_ok) {
      if (!defaults.TooManyNotOk(static_cast<size_t>(counts.first), static_cast<size_t>(counts.second))) continue;
      left_out[sequence] = path + " has " + std::to_string(counts.first) + " of its " +
                           std::to_string(counts.second) + " runs not ok";
    }
  }
  for (const auto& [sequence, why] : left_out) read.erase(sequence);
  std::map<std::string, std::vector<MaskScores>> sequences;
  for (const auto& [sequence, masks] : read) {
    for (const auto& [name, runs] : masks) {
      sequences[sequence].push_back({name, runs.mask, runs.figures.Medians(), RunMedians{}, runs.usms});
    }
  }
  return sequences;
}

// The first 16 hex digits of the SHA-256 of rgb/*.png concatenated in name order.
std::string RgbChecksum(const fs::path& sequence) {
  const std::string command = "cd '" + sequence.string() +
                              "' && LC_ALL=C ls rgb/*.png | LC_ALL=C sort | xargs cat | sha256sum | cut -c1-16";
  std::string out;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[64];
    while (fgets(buffer, sizeof buffer, pipe)) out += buffer;
    pclose(pipe);
  }
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

std::vector<double> Ranks(const std::vector<double>& values) {
  std::vector<size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(values.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && values[order[j + 1]] == values[order[i]]) ++j;
    for (size_t k = i; k <= j; ++k) ranks[order[k]] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return ranks;
}

double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  const double n = static_cast<double>(ra.size()), mean = (n - 1) / 2;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean), saa += (ra[i] - mean) * (ra[i] - mean), sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

std::string Fixed3(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", value);
  return text;
}

// Over one mask there is no ranking to compare: no rho, rather than 0 in the medians.
std::optional<double> Spearman(const std::vector<MaskScores>& masks) {
  if (masks.size() < 2) return std::nullopt;
  std::vector<double> a, b;
  for (const auto& m : masks) a.push_back(m.orbslam2.usm), b.push_back(m.orbvo.usm);
  return Spearman(a, b);
}

// The reference against itself: rho between its run i and run j over the masks, min and max over
// the pairs (nothing when it has fewer than two runs of every mask).
std::optional<std::pair<double, double>> RunVsRun(const std::vector<MaskScores>& masks) {
  size_t runs = masks.front().orbslam2_runs.size();
  for (const auto& m : masks) runs = std::min(runs, m.orbslam2_runs.size());
  if (runs < 2) return std::nullopt;
  std::pair<double, double> range{1.0, -1.0};
  for (size_t i = 0; i < runs; ++i) {
    for (size_t j = i + 1; j < runs; ++j) {
      std::vector<double> a, b;
      for (const auto& m : masks) a.push_back(m.orbslam2_runs[i]), b.push_back(m.orbslam2_runs[j]);
      const double rho = Spearman(a, b);
      range = {std::min(range.first, rho), std::max(range.second, rho)};
    }
  }
  return range;
}

long Masked(const std::string& mask) { return std::count(mask.begin(), mask.end(), '1'); }

double Regret(const std::vector<MaskScores>& masks) {
  const MaskScores* chosen = &masks.front();
  double best = masks.front().orbslam2.usm;
  for (const auto& m : masks) {
    best = std::max(best, m.orbslam2.usm);
    const double usm = m.orbvo.usm, chosen_usm = chosen->orbvo.usm;
    if (usm > chosen_usm || (usm == chosen_usm && Masked(m.mask) > Masked(chosen->mask))) chosen = &m;
  }
  return best - chosen->orbslam2.usm;
}

// DIR/<sequence>/<mask>-<seed>.trace beside the poses: per frame the columns of the ORB-SLAM2
// server adapter's ORBSLAM2_SERVER_TRACE (local mapping always idle), so that one reader serves
// both.
void WriteTrackingTrace(const std::string& dir, const std::string& sequence, const std::string& mask, uint64_t seed,
                        const TrackingTrace& trace) {
  std::ofstream out(RunFile(dir, sequence, mask, seed, ".trace"));
  for (const TrackingTraceFrame& t : trace) {
    out << t.frame << ' ' << t.keypoints << ' ' << t.inliers << ' ' << t.tracked_close << ' ' << t.untracked_close
        << ' ' << t.points_made << ' ' << t.keyframes_made << ' ' << t.state << " 1 " << t.reference << ' '
        << t.ref_matches << ' ' << t.ref_points << ' ' << t.ref_own << ' ' << t.ref_own_counted << ' ' << t.ref_own_far
        << ' ' << t.local_keyframes << ' ' << t.local_points << ' ' << t.in_view << ' ' << t.first_stage_inliers << ' '
        << t.local_search_inliers << ' ' << t.outliers << '\n';
  }
}

void ScoreOrbvo(const Sequence& sequence, const FeatureCache& cache, const Trajectory& groundtruth,
                const OrbvoOptions& options, uint64_t first_seed, int runs_per_mask, SensorMode mode,
                const std::string& trajectories, const std::string& name, MaskScores& scores) {
  TemporalMask mask(sequence.Frames(), 1);
  SetColumnFromText(mask, 0, scores.mask);
  const ScoringOptions scoring = ScoringOptions::For(sequence, mode, std::nullopt);
  RunFigures runs;
  for (uint64_t seed = first_seed; seed < first_seed + runs_per_mask; ++seed) {
    TrackingTrace trace;
    const RunResult run = RunOrbvo(cache, sequence.calibration, mask, seed, options, trajectories.empty() ? nullptr : &trace);
    const RunScore score = ScoreRun(sequence, groundtruth, run, scoring);
    if (!trajectories.empty()) {
      WriteRunFrames(trajectories, name, scores.name, seed, run);
      WriteTrackingTrace(trajectories, name, scores.name, seed, trace);
    }
    runs.Add(score.Value(), score.tracking_rate, score.ate_rmse.value_or(-1));
  }
  scores.orbvo = runs.Medians();
}

// The mask as runs of equal bits: "0x40 1x50 0x30".
std::string Runs(const std::string& mask) {
  std::string out;
  for (size_t i = 0; i < mask.size();) {
    size_t j = i;
    while (j < mask.size() && mask[j] == mask[i]) ++j;
    out += (out.empty() ? "" : " ") + std::string(1, mask[i]) + "x" + std::to_string(j - i);
    i = j;
  }
  return out;
}

void PrintMasks(const std::vector<MaskScores>& masks) {
  std::printf("    %-7s %-27s %-27s %s\n", "mask", "ORB-SLAM2 usm / tr / ate", "orbvo usm / tr / ate", "bits");
  for (const auto& m : masks) {
    std::printf("    %-7s %.3f / %.2f / %.3f        %.3f / %.2f / %.3f        %s\n", m.name.c_str(), m.orbslam2.usm,
                m.orbslam2.tracking_rate, m.orbslam2.ate, m.orbvo.usm, m.orbvo.tracking_rate, m.orbvo.ate,
                Runs(m.mask).c_str());
  }
}

// Masks whose median tracking rates differ by at most this: 2 frames of the references' 120. What
// the two SLAMs do (where a map starts, which switch loses it) rather than how they rank.
constexpr double kSameTracking = 0.02;

// The sequences of a file or of one half, summed up: their rhos, worst regret and masks.
struct Fidelity {
  size_t sequences = 0;
  std::vector<double> rhos;  // of the sequences with a rho
  double worst_regret = 0;
  size_t masks = 0, same_tracking = 0;
  void Add(std::optional<double> rho, double regret, size_t n, size_t same) {
    ++sequences, worst_regret = std::max(worst_regret, regret), masks += n, same_tracking += same;
    if (rho) rhos.push_back(*rho);
  }
  std::string MedianRho() const { return rhos.empty() ? "-" : Fixed3(Median(rhos)); }
};

// Adds the sequence's rho and regret to each of `into` (all sequences, and its half).
void Report(const std::string& name, const std::vector<MaskScores>& masks, bool print_masks,
            std::initializer_list<Fidelity*> into) {
  std::map<std::string, const MaskScores*> named;
  for (const auto& m : masks) named[m.name] = &m;
  const std::optional<double> rho = Spearman(masks);
  const double regret = Regret(masks);
  const auto same = static_cast<size_t>(std::count_if(masks.begin(), masks.end(), [](const MaskScores& m) {
    return std::abs(m.orbslam2.tracking_rate - m.orbvo.tracking_rate) <= kSameTracking + 1e-9;
  }));
  for (Fidelity* fidelity : into) fidelity->Add(rho, regret, masks.size(), same);
  // A file of a few masks (one looked at closely) may leave a baseline out.
  auto both = [&](const char* key) {
    const auto it = named.find(key);
    if (it == named.end()) return std::string("-");
    return Fixed3(it->second->orbslam2.usm) + " / " + Fixed3(it->second->orbvo.usm);
  };
  std::string run_vs_run;
  if (const auto range = RunVsRun(masks)) {
    char text[64];
    std::snprintf(text, sizeof text, "; run-vs-run rho %.2f-%.2f", range->first, range->second);
    run_vs_run = text;
  }
  std::printf("  %-20s rho %s, regret %.3f; ORB-SLAM2 / orbvo: never %s, always %s, oracle %s%s; same tracking "
              "rate %zu/%zu\n",
              name.c_str(), rho ? Fixed3(*rho).c_str() : "-", regret, both("never").c_str(), both("always").c_str(),
              both("oracle").c_str(), run_vs_run.c_str(), same, masks.size());
  if (print_masks) PrintMasks(masks);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  OrbvoOptions options;
  bool print_masks = false;
  uint64_t first_seed = 1;
  int runs_per_mask = 3;
  std::string against;  // a second scores file, compared with the first instead of orbvo
  std::vector<std::string> more_runs;  // --more-runs FILE: its runs of the same masks pooled with the reference's
  std::string trajectories;  // --trajectories DIR: each orbvo run's poses, DIR/<sequence>/<mask>-<seed>.txt
  std::set<std::string> validation_seeds;  // --validation: the sequences of these scene seeds
  FeatureCacheOptions cache_options;
  cache_options.mode = SensorMode::kRgbd;
  using Setter = std::function<void(const std::string&)>;
  const auto integer = [](int& field) { return Setter([&field](const std::string& v) { field = std::stoi(v); }); };
  const auto real = [](double& field) { return Setter([&field](const std::string& v) { field = std::stod(v); }); };
  const auto on_off = [](bool& field) { return Setter([&field](const std::string& v) { field = std::stoi(v) != 0; }); };
  const std::map<std::string, Setter> flags = {
      {"--lost", [&](const std::string& v) { options.lost = ParseLostRule(v); }},
      {"--keyframes", integer(options.local_keyframes)},
      {"--remember", integer(options.remember_keyframes)},
      {"--th-depth", real(options.th_depth)},
      {"--features", integer(options.features)},
      {"--init", integer(options.min_init_features)},
      {"--init-keypoints", integer(options.min_init_keypoints)},
      {"--init-keypoints-stereo", integer(options.min_init_keypoints_stereo)},
      {"--restart", integer(options.reset_restart_frames)},
      {"--far", on_off(options.far_points)},
      {"--ref-obs", on_off(options.ref_min_observations)},
      {"--ref-obs-stereo", on_off(options.ref_min_observations_stereo)},
      {"--close-count", on_off(options.close_points_count_tracked)},
      {"--two-stage", on_off(options.two_stage_tracking)},
      {"--orientation", on_off(options.orientation_check)},
      {"--stereo-window", real(options.motion_model_window_stereo)},
      {"--lm", on_off(options.pnp.orbslam2_pose_optimization)},
      {"--hamming", integer(options.max_descriptor_distance)},
      {"--ratio", real(options.match_ratio)},
      {"--same-level", on_off(options.ratio_same_level)},
      {"--radius", real(options.match_radius)},
      {"--local-ba", on_off(options.local_bundle_adjustment)},
      {"--local-ba-stereo", on_off(options.local_bundle_adjustment_stereo)},
      {"--pool", integer(cache_options.pool_per_cell)},
      {"--extractor", [&](const std::string& v) { cache_options.extractor = ParseExtractor(v); }},
      {"--cell", integer(cache_options.cell_size)},
      {"--levels", integer(cache_options.levels)},
      {"--margin", integer(cache_options.mask_margin)},
      {"--seed", [&](const std::string& v) { first_seed = std::stoull(v); }},
      {"--runs", integer(runs_per_mask)},
      {"--mode", [&](const std::string& v) { cache_options.mode = ParseSensorMode(v); }},
      {"--against", [&](const std::string& v) { against = v; }},
      {"--more-runs", [&](const std::string& v) { more_runs.push_back(v); }},
      {"--trajectories", [&](const std::string& v) { trajectories = v; }},
      {"--validation", [&](const std::string& v) {
         std::stringstream in(v);
         for (std::string seed; std::getline(in, seed, ',');) validation_seeds.insert(seed);
       }}};
  while (!args.empty()) {
    if (args[0] == "--masks") {
      print_masks = true;
      args.erase(args.begin());
      continue;
    }
    if (args[0].rfind("--", 0) != 0) break;  // the positional arguments
    const auto flag = flags.find(args[0]);
    if (args.size() < 2 || flag == flags.end()) {
      std::fprintf(stderr, "proxy_fidelity: %s: unknown flag or missing value\n", args[0].c_str());
      return 2;
    }
    flag->second(args[1]);
    args.erase(args.begin(), args.begin() + 2);
  }
  if (runs_per_mask < 1) {
    std::fprintf(stderr, "proxy_fidelity: --runs %d: at least one run per mask\n", runs_per_mask);
    return 2;
  }
  const std::string binary = args.size() > 0 ? args[0] : MASKFARM_BINARY;
  const std::string scores_path = args.size() > 1 ? args[1] : std::string(MASKFARM_SOURCE_DIR) +
                                                                 "/../shared/refdata/orbslam2_scores/scores.jsonl";
  std::map<std::string, std::vector<MaskScores>> sequences, others;
  std::map<std::string, std::string> left_out;  // sequence -> why
  try {
    std::vector<std::string> reference = {scores_path};
    reference.insert(reference.end(), more_runs.begin(), more_runs.end());
    sequences = ReadScores(reference, left_out);
    if (!against.empty()) others = ReadScores({against}, left_out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "proxy_fidelity: %s\n", e.what());
    return 1;
  }
  const std::map<std::string, std::string> checksums = {{"inversion-101", "acb4ecec1aa7e98a"},
                                                        {"late-mover-102", "22fab63ae613cb28"},
                                                        {"static-dominant-103", "bf5be24e27687036"}};
  const SensorMode mode = cache_options.mode;
  const bool rgbd = mode == SensorMode::kRgbd;
  // RGB-D renders where they always were (a machine's renders are reused); others beside them.
  const fs::path dir = fs::temp_directory_path() / "maskfarm_proxy_fidelity" / (rgbd ? "" : SensorModeName(mode));
  Fidelity all, tuning, validation;
  const auto half = [&](const std::string& name) -> Fidelity& {
    return validation_seeds.count(name.substr(name.rfind('-') + 1)) ? validation : tuning;
  };
  std::printf("proxy_fidelity (%s), orbvo lost rule %s, local map of %d keyframes, seeds %llu-%llu per mask:\n",
              SensorModeName(mode).c_str(), LostRuleName(options.lost).c_str(), options.local_keyframes,
              static_cast<unsigned long long>(first_seed),
              static_cast<unsigned long long>(first_seed + runs_per_mask - 1));
  for (const auto& [name, why] : left_out) std::printf("  %-20s left out: %s\n", name.c_str(), why.c_str());
  for (auto& [name, masks] : sequences) {
    if (left_out.count(name)) continue;
    if (!against.empty()) {  // the second file's scores in orbvo's place
      size_t found = 0;
      const std::vector<MaskScores>& other = others[name];
      for (auto& m : masks) {
        for (const auto& o : other) {
          if (o.name == m.name && o.mask == m.mask) m.orbvo = o.orbslam2, ++found;
        }
      }
      if (found < masks.size()) {  // a second file still being made, say: no line on half the masks
        std::printf("  %-20s left out: %s has %zu of its %zu masks\n", name.c_str(), against.c_str(), found,
                    masks.size());
        continue;
      }
      Report(name, masks, print_masks, {&all, &half(name)});
      continue;
    }
    const fs::path path = dir / name;
    const std::string scenario = name.substr(0, name.rfind('-')), seed = name.substr(name.rfind('-') + 1);
    if (!fs::exists(path / "synth.json")) {
      const std::string synth = binary + " synth --scenario " + scenario + " --seed " + seed + " --mode " +
                                SensorModeName(mode) + " --frames 120 --force --out '" + path.string() + "' 2>/dev/null";
      if (std::system(synth.c_str()) != 0) return 1;
    }
    if (rgbd && checksums.count(name) && RgbChecksum(path) != checksums.at(name)) {
      std::fprintf(stderr, "proxy_fidelity: %s: the renderer's frames differ from those ORB-SLAM2 ran on "
                           "(render them from commit 7467182, as ../shared/refdata/orbslam2_scores says)\n",
                   path.c_str());
      return 1;
    }
    const Sequence sequence = ReadSequence(path.string());
    const FeatureCache cache = FeatureCache::Build(sequence, cache_options);
    const Trajectory groundtruth = ReadGroundTruth(sequence);
    for (auto& m : masks) {
      ScoreOrbvo(sequence, cache, groundtruth, options, first_seed, runs_per_mask, mode, trajectories, name, m);
    }
    Report(name, masks, print_masks, {&all, &half(name)});
  }
  if (all.sequences == 0) {
    std::fprintf(stderr, "proxy_fidelity: no sequence to compare\n");
    return 1;
  }
  if (!validation_seeds.empty()) {
    for (const auto& [what, f] : {std::pair<const char*, const Fidelity*>{"tuning", &tuning}, {"validation", &validation}}) {
      if (f->sequences == 0) continue;
      std::printf("proxy_fidelity: %s half (%zu sequences): median rho %s, worst regret %.3f, same tracking rate on "
                  "%zu of %zu masks\n",
                  what, f->sequences, f->MedianRho().c_str(), f->worst_regret, f->same_tracking, f->masks);
    }
  }
  std::printf("proxy_fidelity: median rho %s (target >= 0.9), worst regret %.3f (target <= 0.02), same tracking rate "
              "(within %.2f) on %zu of %zu masks\n",
              all.MedianRho().c_str(), all.worst_regret, kSameTracking, all.same_tracking, all.masks);
  return 0;
}
