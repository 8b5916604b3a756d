#include "annotator/prepared_sequence.h"
#include "annotator/run_scoring.h"
#include "cli/command_line.h"
#include "core/temporal_mask.h"
#include "dataset/sequence_reader.h"
#include "dataset/stereo_rectification.h"
#include "evaluation/trajectory_io.h"
#include "orbvo/orbvo.h"
#include "slam_runner/slam_backend.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

TemporalMask MaskFromFile(const std::string& path, const Sequence& sequence) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open temporal mask");
  std::string line;
  std::getline(in, line);
  TemporalMask mask;
  try {
    mask = ParseMaskLine(line);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ":1: " + e.what());
  }
  if (mask.frames != sequence.Frames() || mask.classes != sequence.Classes()) {
    throw std::runtime_error(path + ": temporal mask is " + std::to_string(mask.frames) +
                             " frames x " + std::to_string(mask.classes) + " classes, the sequence " +
                             std::to_string(sequence.Frames()) + " x " +
                             std::to_string(sequence.Classes()));
  }
  return mask;
}

// orbvo as the options say.
OrbvoOptions OrbvoFromOptions(const po::variables_map& v) {
  OrbvoOptions orbvo;
  orbvo.lost = ParseOption(v, "lost", ParseLostRule);
  return orbvo;
}

// Where `maskfarm slam` keeps the rectified copy of an unrectified stereo pair: beside --cache,
// or in the temporary folder; keyed by the recording's content, so a changed recording is
// rectified again.
std::string RectifiedFolder(const po::variables_map& v, const Sequence& sequence) {
  const std::filesystem::path base = v.count("cache") ? std::filesystem::path(v["cache"].as<std::string>()).parent_path()
                                                      : std::filesystem::temp_directory_path() / "maskfarm-rectified";
  return (base / ("rectified-" + sequence.name + "-" + DataHash(sequence, base.string()))).string();
}

int RunSlam(const po::variables_map& v) {
  Sequence sequence = ReadSequence(v["sequence"].as<std::string>());
  const SensorMode mode =
      v.count("mode") ? ParseOption(v, "mode", ParseSensorMode) : sequence.default_mode;
  if (mode == SensorMode::kStereo && sequence.rig) sequence = RectifyStereo(sequence, RectifiedFolder(v, sequence));
  const int masks = static_cast<int>(v.count("mask-none") + v.count("mask-all") + v.count("mask"));
  if (masks > 1) throw po::error("give at most one of --mask-none, --mask-all, --mask");
  const TemporalMask mask =
      v.count("mask") ? MaskFromFile(v["mask"].as<std::string>(), sequence)
                      : TemporalMask(sequence.Frames(), sequence.Classes(), v.count("mask-all") ? 1 : 0);

  FeatureCacheOptions cache_options;
  cache_options.mode = mode;
  cache_options.extractor = ParseOption(v, "extractor", ParseExtractor);
  const auto start = std::chrono::steady_clock::now();
  const bool cached = v.count("cache") && std::ifstream(v["cache"].as<std::string>()).good();
  const FeatureCache cache = cached ? FeatureCache::Load(v["cache"].as<std::string>())
                                    : FeatureCache::Build(sequence, cache_options);
  if (v.count("cache") && !cached) cache.Save(v["cache"].as<std::string>());
  const double cache_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (cache.Frames() != sequence.Frames() || cache.Mode() != mode ||
      cache.Extractor() != cache_options.extractor) {
    throw std::runtime_error(v["cache"].as<std::string>() + ": feature cache is for another " +
                             "sequence, mode or extractor");
  }

  const RunResult run =
      RunOrbvo(cache, sequence.calibration, mask, v["seed"].as<unsigned long long>(), OrbvoFromOptions(v));
  const Trajectory trajectory = RunTrajectory(sequence, run);
  WriteTumTrajectory(v["out"].as<std::string>(), trajectory);

  nlohmann::json r;
  r["sequence"] = sequence.name;
  r["mode"] = SensorModeName(mode);
  r["frames"] = sequence.Frames();
  r["tracked"] = run.TrackedFrames();
  r["map_resets"] = run.map_resets;
  r["fps"] = run.seconds > 0 ? sequence.Frames() / run.seconds : 0.0;
  r["run_seconds"] = run.seconds;
  r["cache_seconds"] = cache_seconds;
  if (!sequence.groundtruth.empty()) {
    const ScoringOptions scoring = ScoringOptions::For(
        sequence, mode, v.count("lambda") ? std::optional<double>(v["lambda"].as<double>()) : std::nullopt);
    const RunScore score = ScoreRun(sequence, ReadGroundTruth(sequence), run, scoring);
    r["ate_rmse"] = score.ate_rmse ? nlohmann::json(*score.ate_rmse) : nlohmann::json(nullptr);
    r["tracking_rate"] = score.tracking_rate;
    r["usm"] = score.usm ? nlohmann::json(*score.usm) : nlohmann::json(nullptr);
    r["alignment"] = AlignmentName(scoring.alignment);
    r["status"] = score.alignment_status;
    r["lambda"] = scoring.lambda;
  }
  if (v.count("json")) {
    std::cout << r.dump() << "\n";
  } else {
    for (const auto& [key, value] : r.items()) std::cout << key << ": " << value << "\n";
  }
  return kExitOk;
}

// What `--serve` runs every request with, read from the options once.
struct ServeOptions {
  bool own_mode = false;  // --mode given; else each view's own
  SensorMode mode = SensorMode::kRgbd;
  OrbvoOptions orbvo;
};

// One run of the server protocol (slam_runner/server_backend.h): orbvo on the (already masked)
// view, its trajectory written where asked.
void ServeRun(const std::vector<std::string>& request, const ServeOptions& options) {
  if (request.size() != 5) {
    throw std::runtime_error("expected 'maskfarm run<TAB>seed<TAB>view<TAB>list<TAB>output', got " +
                             std::to_string(request.size()) + " fields");
  }
  const Sequence sequence = ReadSequence(request[2]);
  FeatureCacheOptions cache_options;
  cache_options.mode = options.own_mode ? options.mode : sequence.default_mode;
  const FeatureCache cache = FeatureCache::Build(sequence, cache_options);
  const TemporalMask none(sequence.Frames(), sequence.Classes(), 0);  // the view's images are masked
  const RunResult run = RunOrbvo(cache, sequence.calibration, none, std::stoull(request[1]), options.orbvo);
  WriteTumTrajectory(request[4], RunTrajectory(sequence, run));
}

// `maskfarm slam --serve`: the embedded SLAM as a SLAM server, one run per line on stdin until EOF.
int Serve(const po::variables_map& v) {
  // Bad options fail here, once, not in every run.
  ServeOptions options;
  options.orbvo = OrbvoFromOptions(v);
  options.own_mode = v.count("mode") > 0;
  if (options.own_mode) options.mode = ParseOption(v, "mode", ParseSensorMode);
  std::cout << "maskfarm ready" << std::endl;
  for (std::string line; std::getline(std::cin, line);) {
    std::vector<std::string> request;
    for (size_t at = 0;;) {
      const size_t tab = line.find('\t', at);
      request.push_back(line.substr(at, tab - at));
      if (tab == std::string::npos) break;
      at = tab + 1;
    }
    try {
      if (request[0] != "maskfarm run") throw std::runtime_error("unknown request '" + line.substr(0, 60) + "'");
      ServeRun(request, options);
      std::cout << "maskfarm done" << std::endl;
    } catch (const std::exception& e) {
      std::string why = e.what();
      for (char& c : why) c = c == '\n' ? ' ' : c;
      std::cout << "maskfarm failed " << why << std::endl;
    }
  }
  return kExitOk;
}

}  // namespace

int SlamCommand(const std::vector<std::string>& args) {
  po::options_description options("slam options");
  options.add_options()
      ("sequence", po::value<std::string>(), "sequence directory")
      ("serve", "be a SLAM server (backend type \"server\"): read runs on stdin, one per line, until EOF")
      ("mode", po::value<std::string>(), "rgbd, stereo or mono (default: the sequence's)")
      ("mask-none", "apply no semantic mask (default)")
      ("mask-all", "apply every class's mask on every frame")
      ("mask", po::value<std::string>(), "temporal mask file: one line in `maskfarm sample` format")
      ("seed", po::value<unsigned long long>()->default_value(0), "RANSAC seed of the run")
      ("lost", po::value<std::string>()->default_value("relocalize"), "tracking loss: relocalize (as ORB-SLAM2) or reinit")
      ("extractor", po::value<std::string>()->default_value("pool"),
       "front end: pool (orbvo's) or orbslam2 (ORB-SLAM2's extractor under each mask)")
      ("out", po::value<std::string>(), "trajectory to write (TUM format)")
      ("cache", po::value<std::string>(), "feature cache file: loaded if present, else built and saved")
      ("lambda", po::value<double>(), "USM lambda, 1/m (default 10, 0.1 for KITTI)")
      ("json", "print one JSON object");
  return RunCommand("slam", "--sequence DIR --out TRAJ.txt [options]\n       maskfarm slam --serve [--mode M]",
                    options, args, [](const po::variables_map& v) {
                      if (v.count("serve")) return Serve(v);
                      for (const char* required : {"sequence", "out"}) {
                        if (!v.count(required)) throw po::required_option(required);
                      }
                      return RunSlam(v);
                    });
}

}  // namespace maskfarm
