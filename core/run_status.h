#pragma once
// How one SLAM run ended, as the SLAM backends report it and the database records it.

#include "core/enum_names.h"

namespace maskfarm {

enum class RunStatus {
  kOk,       // the SLAM ran to the end (it may still have tracked little)
  kCrashed,  // signal or non-zero exit of the SLAM or of the worker running it
  kTimeout,  // killed after run_timeout
  kFailed,   // ended, but left no usable trajectory
  // Ended with a trajectory, but one without evidence: it tracked no frame, or none of its poses
  // is at a ground-truth stamp. A real outcome (its score is 0), but no proof of anything: a
  // sequence whose baselines only get lost runs is not labelled.
  kLost,
  // Not done at all, for a reason outside the SLAM (its program could not be started, the worker
  // failed on the task): not a score, so a resumed job plans the run again.
  kError,
};

// Whether a recorded run is final: everything but an error, which is tried again on resume.
inline bool IsFinal(RunStatus status) { return status != RunStatus::kError; }

inline constexpr EnumName<RunStatus> kRunStatusNames[] = {{RunStatus::kOk, "ok"},
                                                          {RunStatus::kCrashed, "crashed"},
                                                          {RunStatus::kTimeout, "timeout"},
                                                          {RunStatus::kFailed, "failed"},
                                                          {RunStatus::kLost, "lost"},
                                                          {RunStatus::kError, "error"}};

inline std::string RunStatusName(RunStatus status) { return NameOf(kRunStatusNames, status); }
inline RunStatus ParseRunStatus(const std::string& name) {
  return ParseName(kRunStatusNames, name, "run status");
}

}  // namespace maskfarm
