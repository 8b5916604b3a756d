#include "db/records.h"

#include <stdexcept>

namespace maskfarm {

std::string RunKindName(RunKind kind) {
  switch (kind) {
    case RunKind::kSample: return "sample";
    case RunKind::kCandidate: return "candidate";
    case RunKind::kBaseline: return "baseline";
  }
  return "?";
}

RunKind ParseRunKind(const std::string& name) {
  if (name == "sample") return RunKind::kSample;
  if (name == "candidate") return RunKind::kCandidate;
  if (name == "baseline") return RunKind::kBaseline;
  throw std::invalid_argument("unknown run kind '" + name + "'");
}

}  // namespace maskfarm
