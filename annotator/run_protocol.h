#pragma once
// The lines the coordinator and its workers exchange: one JSON object per line.

#include "annotator/planned_run.h"
#include "db/records.h"

#include <string>

namespace maskfarm {

// A task: the planned run, mask included (in `maskfarm sample`'s line format).
std::string TaskLine(const PlannedRun& run);
PlannedRun ParseTaskLine(const std::string& line);

// A worker's answer: the run's outcome as a RunRecord without its key fields.
std::string RunReplyLine(const RunRecord& record);
RunRecord ParseRunReply(const std::string& line);  // throws std::runtime_error on garbage

}  // namespace maskfarm
