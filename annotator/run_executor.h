#pragma once
// Doing planned runs: on worker processes (a crash or a hang costs one run, never the farm), each
// finished run handed back as a record to commit at once.

#include "annotator/farm_config.h"
#include "annotator/planned_run.h"
#include "annotator/prepared_sequence.h"
#include "annotator/worker_pool.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace maskfarm {

// Receives each finished run (key fields filled in), to commit it.
using RecordRun = std::function<void(const RunRecord&)>;

// Does `runs`; `what` names them in progress lines. The job loop takes this as a parameter, so
// tests drive stages with runs done in-process.
using ExecuteRuns = std::function<void(const std::vector<PlannedRun>& runs, const std::string& what,
                                       const RecordRun& record)>;

class WorkerRunExecutor {
 public:
  // `database` places the workers' scratch folder and config; `jobs` 0 = UsableCpus().
  WorkerRunExecutor(const PreparedSequence& prepared, const FarmConfig& config,
                    const std::string& database, int jobs, bool progress);

  // Runs on `jobs` worker processes, started on first use. A run whose worker crashed or hung is
  // tried again up to `retries` times, then recorded as the failure it is. A worker that cannot
  // even start (its input broke under it) stops the job with its error line.
  void operator()(const std::vector<PlannedRun>& runs, const std::string& what,
                  const RecordRun& record);

 private:
  void StartWorkers();
  RunRecord FailedRun(const WorkerOutcome& outcome) const;

  const PreparedSequence& prepared_;
  const FarmConfig& config_;
  std::string database_;
  int jobs_;
  bool progress_;
  size_t workers_ = 1;
  std::unique_ptr<WorkerPool> pool_;
};

}  // namespace maskfarm
