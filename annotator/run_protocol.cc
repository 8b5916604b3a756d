#include "annotator/run_protocol.h"

#include <nlohmann/json.hpp>

#include <stdexcept>

namespace maskfarm {

std::string TaskMessage(const PlannedRun& run) {
  return nlohmann::json{{"kind", RunKindName(run.kind)},
                        {"item", run.item},
                        {"repetition", run.repetition},
                        {"seed", run.seed},
                        {"mask", FormatMaskLine(*run.mask)}}
      .dump();
}

PlannedRun ParseTaskMessage(const std::string& message) {
  const auto j = nlohmann::json::parse(message);
  PlannedRun run;
  run.kind = ParseRunKind(j.at("kind").get<std::string>());
  run.item = j.at("item").get<std::string>();
  run.repetition = j.at("repetition").get<int>();
  run.seed = j.at("seed").get<uint64_t>();
  run.mask = std::make_shared<const TemporalMask>(ParseMaskLine(j.at("mask").get<std::string>()));
  return run;
}

std::string ReplyMessage(const RunRecord& r) {
  nlohmann::json j = {{"status", RunStatusName(r.status)},
                      {"exit_code", r.exit_code},
                      {"stderr_tail", r.stderr_tail},
                      {"frames", r.frames},
                      {"tracked", r.tracked},
                      {"tracking_rate", r.tracking_rate},
                      {"score", r.score},
                      {"seconds", r.seconds}};
  j["ate_rmse"] = r.ate_rmse ? nlohmann::json(*r.ate_rmse) : nlohmann::json(nullptr);
  j["usm"] = r.usm ? nlohmann::json(*r.usm) : nlohmann::json(nullptr);
  return j.dump();
}

std::string ErrorReplyMessage(const std::string& error) {
  return nlohmann::json{{"error", error}}.dump();
}

RunRecord ParseReply(const std::string& message) {
  try {
    const auto j = nlohmann::json::parse(message);
    RunRecord r;
    if (j.contains("error")) {
      r.status = RunStatus::kError;
      r.stderr_tail = "maskfarm worker: " + j.at("error").get<std::string>();
      return r;
    }
    r.status = ParseRunStatus(j.at("status").get<std::string>());
    r.exit_code = j.at("exit_code").get<int>();
    r.stderr_tail = j.at("stderr_tail").get<std::string>();
    r.frames = j.at("frames").get<int>();
    r.tracked = j.at("tracked").get<int>();
    r.tracking_rate = j.at("tracking_rate").get<double>();
    r.score = j.at("score").get<double>();
    r.seconds = j.at("seconds").get<double>();
    if (!j.at("ate_rmse").is_null()) r.ate_rmse = j.at("ate_rmse").get<double>();
    if (!j.at("usm").is_null()) r.usm = j.at("usm").get<double>();
    return r;
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("worker reply is not a run result: ") + e.what());
  }
}

}  // namespace maskfarm
