#pragma once
// The messages the coordinator and its workers exchange (JSON, framed: annotator/frame_protocol.h).

#include "annotator/planned_run.h"
#include "db/records.h"

#include <string>

namespace maskfarm {

// A task: the planned run, mask included (in `maskfarm sample`'s line format).
std::string TaskMessage(const PlannedRun& run);
PlannedRun ParseTaskMessage(const std::string& message);

// A worker's answer: the run's outcome as a RunRecord without its key fields, or the error that
// kept the worker from doing the task (read back as a kError run with the message as its tail).
std::string ReplyMessage(const RunRecord& record);
std::string ErrorReplyMessage(const std::string& error);
RunRecord ParseReply(const std::string& message);  // throws std::runtime_error on garbage

}  // namespace maskfarm
