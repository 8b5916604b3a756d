#pragma once
// The lines the coordinator and its workers exchange: one JSON object per line.

#include "db/records.h"

#include <cstdint>
#include <string>

namespace maskfarm {

struct RunTask {
  RunKind kind = RunKind::kSample;
  std::string item;
  int repetition = 0;
  uint64_t seed = 0;
  std::string mask;  // `maskfarm sample` line format

  std::string ToLine() const;
  static RunTask FromLine(const std::string& line);
};

// A worker's answer: the run's outcome as a RunRecord without its key fields.
std::string RunReplyLine(const RunRecord& record);
RunRecord ParseRunReply(const std::string& line);  // throws std::runtime_error on garbage

}  // namespace maskfarm
