#include "annotator/run_protocol.h"

#include <nlohmann/json.hpp>

#include <stdexcept>

namespace maskfarm {

std::string RunTask::ToLine() const {
  return nlohmann::json{{"kind", RunKindName(kind)}, {"item", item}, {"repetition", repetition},
                        {"seed", seed}, {"mask", mask}}
      .dump();
}

RunTask RunTask::FromLine(const std::string& line) {
  const auto j = nlohmann::json::parse(line);
  RunTask t;
  t.kind = ParseRunKind(j.at("kind").get<std::string>());
  t.item = j.at("item").get<std::string>();
  t.repetition = j.at("repetition").get<int>();
  t.seed = j.at("seed").get<uint64_t>();
  t.mask = j.at("mask").get<std::string>();
  return t;
}

std::string RunReplyLine(const RunRecord& r) {
  nlohmann::json j = {{"status", r.status},   {"exit_code", r.exit_code}, {"stderr_tail", r.stderr_tail},
                      {"frames", r.frames},   {"tracked", r.tracked},     {"tracking_rate", r.tracking_rate},
                      {"score", r.score},     {"seconds", r.seconds}};
  j["ate_rmse"] = r.ate_rmse ? nlohmann::json(*r.ate_rmse) : nlohmann::json(nullptr);
  j["usm"] = r.usm ? nlohmann::json(*r.usm) : nlohmann::json(nullptr);
  return j.dump();
}

RunRecord ParseRunReply(const std::string& line) {
  try {
    const auto j = nlohmann::json::parse(line);
    RunRecord r;
    r.status = j.at("status").get<std::string>();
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
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("worker reply is not a run result: ") + e.what());
  }
}

}  // namespace maskfarm
