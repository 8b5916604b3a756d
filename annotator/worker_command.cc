// `maskfarm worker`: the process the farm runs SLAM runs in (started by the coordinator, not by
// people). It reads one RunTask per line on stdin and answers one result line on stdout.
#include "annotator/command_line.h"
#include "annotator/farm_config.h"
#include "annotator/mask_conversion.h"
#include "annotator/run_protocol.h"
#include "dataset/sequence_reader.h"
#include "slam_runner/command_backend.h"
#include "slam_runner/orbvo.h"
#include "slam_runner/run_scoring.h"

#include <filesystem>
#include <iostream>
#include <memory>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

std::unique_ptr<SlamBackend> MakeBackend(const Sequence& sequence, const FarmConfig& config,
                                         SensorMode mode, const po::variables_map& v) {
  const std::string workdir = v["workdir"].as<std::string>();
  if (config.backend == "orbvo") {
    OrbvoOptions orbvo;
    orbvo.features = config.features;
    FeatureCacheOptions cache;
    cache.mode = mode;
    auto backend = std::make_unique<OrbvoBackend>(orbvo, cache);
    backend->SetCache(sequence, std::make_shared<const FeatureCache>(FeatureCache::Load(v["cache"].as<std::string>())));
    return backend;
  }
  CommandBackendOptions options;
  options.command = config.command.command;
  options.trajectory_format = config.command.trajectory_format;
  options.timeout_seconds = config.run_timeout;
  options.work_dir = workdir + "/runs";
  options.mode = mode;
  options.view.cache_dir = workdir + "/masked";
  options.view.mask_margin = config.command.mask_margin;
  std::filesystem::create_directories(options.work_dir);
  return std::make_unique<CommandBackend>(options);
}

int Serve(const po::variables_map& v) {
  const Sequence sequence = ReadSequence(v["sequence"].as<std::string>());
  const FarmConfig config = FarmConfig::FromFile(v["config"].as<std::string>());
  const SensorMode mode = ParseSensorMode(v["mode"].as<std::string>());
  const Trajectory groundtruth = ReadGroundTruth(sequence);
  const auto backend = MakeBackend(sequence, config, mode, v);
  ScoringOptions scoring;
  scoring.alignment = mode == SensorMode::kMono ? AlignmentKind::kSim3 : AlignmentKind::kSe3;
  scoring.lambda = v["lambda"].as<double>();
  std::string line;
  while (std::getline(std::cin, line)) {
    const RunTask task = RunTask::FromLine(line);
    const RunResult run = backend->Run(sequence, ToSchedule(ParseMaskLine(task.mask)), task.seed);
    const RunScore score = ScoreRun(sequence, groundtruth, run, scoring);
    RunRecord record;
    record.status = run.status;
    record.exit_code = run.exit_code;
    record.stderr_tail = run.log_tail;
    record.frames = score.frames;
    record.tracked = score.tracked;
    record.tracking_rate = score.tracking_rate;
    record.ate_rmse = score.ate_rmse;
    record.usm = score.usm;
    record.score = score.Value();
    record.seconds = run.seconds;
    std::cout << RunReplyLine(record) << std::endl;
  }
  return kExitOk;
}

}  // namespace

int WorkerCommand(const std::vector<std::string>& args) {
  po::options_description options("worker options (started by `maskfarm annotate`)");
  options.add_options()
      ("sequence", po::value<std::string>()->required(), "sequence directory")
      ("config", po::value<std::string>()->required(), "farm config file")
      ("mode", po::value<std::string>()->required(), "rgbd, stereo or mono")
      ("cache", po::value<std::string>()->default_value(""), "feature cache file (orbvo)")
      ("workdir", po::value<std::string>()->required(), "scratch folder")
      ("lambda", po::value<double>()->required(), "USM lambda, 1/m");
  return RunCommand("worker", "--sequence DIR --config FILE --mode M --workdir DIR --lambda X",
                    options, args, Serve);
}

}  // namespace maskfarm
