#include "annotator/run_executor.h"

#include "annotator/progress.h"
#include "annotator/run_order.h"
#include "annotator/run_protocol.h"
#include "core/usable_cpus.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

// The running binary itself, not the file at its path: a maskfarm rebuilt or reinstalled during a
// long job must not break the job's workers (and workers must speak the coordinator's protocol).
std::string SelfExecutable() { return "/proc/self/exe"; }

void WriteWorkerConfig(const FarmConfig& config, const std::string& path) {
  std::ofstream out(path);
  out << config.ToJson().dump(2) << "\n";
  if (!out) throw std::runtime_error(path + ": cannot write (disk full?)");
}

// Test hook: MASKFARM_TEST_KILL_AFTER_RUNS=N makes the coordinator SIGKILL itself right after it
// commits its Nth run, and =KIND:N after its Nth run of that kind (e.g. refine:3), so tests kill
// at chosen points of the job instead of at chosen times.
struct KillPoint {
  std::optional<RunKind> kind;  // none: runs of every kind count
  long left = 0;
};

KillPoint ReadKillPoint() {
  const char* value = std::getenv("MASKFARM_TEST_KILL_AFTER_RUNS");
  if (!value) return {};
  const std::string text = value;
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return {std::nullopt, std::atol(text.c_str())};
  return {ParseRunKind(text.substr(0, colon)), std::atol(text.c_str() + colon + 1)};
}

void KillAfterRunsHook(RunKind kind) {
  static KillPoint point = ReadKillPoint();
  if (point.kind && kind != *point.kind) return;
  if (point.left > 0 && --point.left == 0) ::raise(SIGKILL);
}

void CopyKey(const PlannedRun& run, const std::string& sequence, int attempts, RunRecord& record) {
  record.sequence = sequence;
  record.kind = run.kind;
  record.item = run.item;
  record.repetition = run.repetition;
  record.seed = run.seed;
  record.attempts = attempts;
}

}  // namespace

WorkerRunExecutor::WorkerRunExecutor(const PreparedSequence& prepared, const FarmConfig& config,
                                     const std::string& database, int jobs, bool progress)
    : prepared_(prepared), config_(config), database_(database), jobs_(jobs), progress_(progress) {}

void WorkerRunExecutor::StartWorkers() {
  // Keyed by the data: masked images and views of changed data are never reused.
  const fs::path work = fs::path(WorkDir(database_)) / prepared_.sequence.name / prepared_.data_hash;
  fs::create_directories(work);
  const std::string config_path = (work / "config.json").string();
  WriteWorkerConfig(config_, config_path);
  char lambda[32];
  std::snprintf(lambda, sizeof lambda, "%.17g", prepared_.lambda);
  const int jobs = jobs_ > 0 ? jobs_ : UsableCpus();
  workers_ = static_cast<size_t>(std::max(1, jobs));
  pool_ = std::make_unique<WorkerPool>(
      std::vector<std::string>{SelfExecutable(), "worker", "--sequence", prepared_.sequence.root,
                               "--config", config_path, "--mode", SensorModeName(prepared_.mode),
                               "--cache", prepared_.cache_path, "--workdir", work.string(),
                               "--lambda", lambda, "--rectified", prepared_.rectified_dir},
      static_cast<int>(workers_));
}

RunRecord WorkerRunExecutor::FailedRun(const WorkerOutcome& outcome) const {
  const size_t error_at = outcome.stderr_tail.find("maskfarm worker: error:");
  if (error_at != std::string::npos) {
    // Committed runs stay; the job resumes once the cause is fixed.
    const std::string line = outcome.stderr_tail.substr(error_at);
    throw std::runtime_error(line.substr(0, line.find('\n')));
  }
  RunRecord record;
  record.status = outcome.timed_out ? RunStatus::kTimeout : RunStatus::kCrashed;
  record.exit_code = outcome.exit_status;
  record.stderr_tail = outcome.stderr_tail;
  record.frames = prepared_.sequence.Frames();
  return record;
}

void WorkerRunExecutor::operator()(const std::vector<PlannedRun>& runs, const std::string& what,
                                   const RecordRun& record) {
  if (runs.empty()) return;
  if (!pool_) StartWorkers();
  Progress progress(what, static_cast<long>(runs.size()), progress_);
  // An external SLAM's own timeout comes first; a server may also take run_timeout to get ready.
  const double timeout = config_.backend == "orbvo"     ? config_.run_timeout
                         : config_.backend == "server" ? 2 * config_.run_timeout + 60.0
                                                       : config_.run_timeout + 60.0;
  std::vector<int> attempts(runs.size(), 0);
  // Each worker's lane in the order that shares the most work (annotator/run_order.h), two tasks
  // ahead of it, not all: a task carries its mask (700 kB at 10^5 frames).
  std::vector<std::deque<size_t>> lanes = RunLanes(runs, workers_);
  std::vector<size_t> lane_of(runs.size(), 0), in_flight(lanes.size(), 0);
  auto submit_more = [&] {
    for (size_t lane = 0; lane < lanes.size(); ++lane) {
      if (lanes[lane].empty() && in_flight[lane] < 2) StealHalf(lanes, lane);
      for (; !lanes[lane].empty() && in_flight[lane] < 2; ++in_flight[lane]) {
        const size_t id = lanes[lane].front();
        lanes[lane].pop_front();
        lane_of[id] = lane;
        pool_->Submit({id, TaskMessage(runs[id]), timeout, static_cast<int>(lane)});
      }
    }
  };
  submit_more();
  long finished = 0;
  while (auto outcome = pool_->Next()) {
    const PlannedRun& run = runs[outcome->id];
    const int attempt = ++attempts[outcome->id];
    RunRecord result = outcome->answered ? ParseReply(outcome->reply) : FailedRun(*outcome);
    const bool failed =
        result.status == RunStatus::kCrashed || result.status == RunStatus::kTimeout;
    if (failed && attempt <= config_.retries) {
      pool_->Submit({outcome->id, TaskMessage(run), timeout, static_cast<int>(lane_of[outcome->id])});
      continue;
    }
    --in_flight[lane_of[outcome->id]];
    if (result.frames == 0) result.frames = prepared_.sequence.Frames();
    CopyKey(run, prepared_.sequence.name, attempt, result);
    record(result);
    KillAfterRunsHook(run.kind);
    progress.Update(++finished);
    submit_more();
  }
  progress.Finish();
}

}  // namespace maskfarm
