#include "annotator/worker.h"

#include "annotator/farm_config.h"
#include "annotator/frame_protocol.h"
#include "annotator/run_protocol.h"
#include "annotator/run_scoring.h"
#include "dataset/sequence_reader.h"
#include "dataset/stereo_rectification.h"
#include "slam_runner/command_backend.h"
#include "slam_runner/orbvo_backend.h"
#include "slam_runner/server_backend.h"

#include <filesystem>
#include <iostream>
#include <memory>

namespace maskfarm {

namespace {

std::unique_ptr<SlamBackend> MakeBackend(const Sequence& sequence, const FarmConfig& config,
                                         SensorMode mode, const WorkerOptions& worker) {
  if (config.backend == "orbvo") {
    OrbvoOptions orbvo;
    orbvo.features = config.features;
    orbvo.lost = ParseLostRule(config.lost);
    FeatureCacheOptions cache;
    cache.mode = mode;
    // A worker's runs come in the order that shares the most work (run_order.h).
    std::optional<SharedPrefixOptions> sharing;
    if (config.share_prefixes) sharing = SharedPrefixOptions{};
    auto backend = std::make_unique<OrbvoBackend>(orbvo, cache, sharing);
    backend->SetCache(sequence,
                      std::make_shared<const FeatureCache>(FeatureCache::Load(worker.cache)));
    return backend;
  }
  CommandBackendOptions options;
  options.command = config.command.command;
  options.trajectory_format = config.command.trajectory_format;
  options.timeout_seconds = config.run_timeout;
  options.work_dir = worker.workdir + "/runs";
  options.mode = mode;
  // Keyed by what shapes a masked image besides the data (the work folder is keyed by that).
  options.view.cache_dir = worker.workdir + "/masked-m" + std::to_string(config.command.mask_margin);
  options.view.mask_margin = config.command.mask_margin;
  // A SLAM that takes masks gets them as files, and the original images.
  options.view.mask_files = config.command.MaskFiles();
  options.view.time_scale = config.command.time_scale;
  std::filesystem::create_directories(options.work_dir);
  if (config.backend == "server") return std::make_unique<ServerBackend>(options);
  return std::make_unique<CommandBackend>(options);
}

RunRecord Outcome(const RunResult& run, const RunScore& score) {
  RunRecord record;
  record.status = run.status;
  record.exit_code = run.exit_code;
  record.stderr_tail = run.log_tail;
  if (run.status == RunStatus::kOk && (score.tracked == 0 || score.matched == 0)) {
    record.status = RunStatus::kLost;
    record.stderr_tail += score.tracked == 0 ? "maskfarm: the run tracked no frame"
                                             : "maskfarm: no pose of the run is within 0.02 s of a ground-truth stamp";
  }
  record.frames = score.frames;
  record.tracked = score.tracked;
  record.tracking_rate = score.tracking_rate;
  record.ate_rmse = score.ate_rmse;
  record.usm = score.usm;
  record.score = score.Value();
  record.seconds = run.seconds;
  return record;
}

}  // namespace

void ServeRuns(const WorkerOptions& options, int task_fd, int reply_fd) {
  Sequence sequence = ReadSequence(options.sequence);
  if (!options.rectified.empty()) sequence = RectifyStereo(sequence, options.rectified);
  const FarmConfig config = FarmConfig::FromFile(options.config);
  const SensorMode mode = ParseSensorMode(options.mode);
  const Trajectory groundtruth = ReadGroundTruth(sequence);
  const auto backend = MakeBackend(sequence, config, mode, options);
  const ScoringOptions scoring = ScoringOptions::For(sequence, mode, options.lambda);
  while (const auto message = ReadFrame(task_fd)) {
    std::string reply;
    try {
      const PlannedRun task = ParseTaskMessage(*message);
      const RunResult run = backend->Run(sequence, *task.mask, task.seed);
      reply = ReplyMessage(Outcome(run, ScoreRun(sequence, groundtruth, run, scoring)));
    } catch (const std::exception& e) {
      reply = ErrorReplyMessage(e.what());
    }
    WriteFrame(reply_fd, reply);
  }
}

}  // namespace maskfarm
