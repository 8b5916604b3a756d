#include "annotator/farm_config.h"

#include "aggregator/aggregation_options.h"
#include "sampler/random.h"
#include "orbvo/feature_cache.h"
#include "orbvo/options.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

namespace maskfarm {

FarmConfig::FarmConfig() : thresholds(AggregationOptions::DefaultThresholds()) {}

namespace {

// Part of every config hash: bumped when the same config gives other results (a new code
// version's scoring or stages), so a database is never resumed across such a change.
const std::string kConfigFormat = "maskfarm-config-2|";

[[noreturn]] void Bad(const std::string& source, const std::string& what) {
  throw std::invalid_argument(source + ": " + what);
}

template <typename T>
T Get(const nlohmann::json& json, const std::string& key, const std::string& source) {
  try {
    return json.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    Bad(source, "'" + key + "' has the wrong type");
  }
}

// A whole number within [lowest, highest], as JSON gives it: 8 or 8.0, never 8.5, and never a
// value that would wrap (nlohmann converts 4294967298 to an int as 2).
long long GetWhole(const nlohmann::json& json, const std::string& key, const std::string& source,
                   long long lowest, long long highest) {
  const nlohmann::json& value = json.at(key);
  const std::string name = "'" + key + "'";
  if (value.is_number_unsigned() && value.get<unsigned long long>() > static_cast<unsigned long long>(highest)) {
    Bad(source, name + " is " + value.dump() + ", more than " + std::to_string(highest));
  }
  if (value.is_number_float()) {
    const double number = value.get<double>();
    if (!std::isfinite(number) || std::floor(number) != number) Bad(source, name + " must be a whole number, got " + value.dump());
    if (number < static_cast<double>(lowest) || number > static_cast<double>(highest)) {
      Bad(source, name + " is " + value.dump() + ", outside " + std::to_string(lowest) + ".." + std::to_string(highest));
    }
    return static_cast<long long>(number);
  }
  if (!value.is_number_integer()) Bad(source, name + " has the wrong type (a whole number)");
  const long long number = value.get<long long>();
  if (number < lowest || number > highest) {
    Bad(source, name + " is " + value.dump() + ", outside " + std::to_string(lowest) + ".." + std::to_string(highest));
  }
  return number;
}

int GetInt(const nlohmann::json& json, const std::string& key, const std::string& source) {
  return static_cast<int>(GetWhole(json, key, source, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

// "backend": "orbvo", or an object for an external SLAM.
void ReadBackend(const nlohmann::json& b, const std::string& source, FarmConfig& c) {
  if (b.is_string()) {
    c.backend = b.get<std::string>();
    return;
  }
  if (!b.is_object()) Bad(source, "'backend' must be \"orbvo\" or an object {\"type\": \"command\", \"command\": ...}");
  static const std::set<std::string> backend_keys = {"type", "command", "trajectory_format", "mask_margin",
                                                     "time_scale", "mask_files"};
  for (const auto& [key, value] : b.items()) {
    if (!backend_keys.count(key)) Bad(source, "unknown key 'backend." + key + "'");
  }
  c.backend = b.value("type", std::string("command"));
  c.command.command = Get<std::string>(b, "command", source);
  if (b.contains("trajectory_format")) c.command.trajectory_format = Get<std::string>(b, "trajectory_format", source);
  if (b.contains("mask_margin")) c.command.mask_margin = GetInt(b, "mask_margin", source);
  if (b.contains("time_scale")) c.command.time_scale = Get<double>(b, "time_scale", source);
  if (b.contains("mask_files")) c.command.mask_files = Get<bool>(b, "mask_files", source);
}

}  // namespace

FarmConfig FarmConfig::FromJson(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object()) Bad(source, "the config must be a JSON object");
  static const std::set<std::string> known = {"samples", "runs", "k0", "k1", "thresholds",
                                              "sigma_a", "sigma_r", "lambda", "seed", "backend",
                                              "mode", "run_timeout", "retries", "features", "lost",
                                              "label_min_runs", "max_failure_rate", "eval_runs",
                                              "method", "refine_budget", "max_planned_runs", "noise",
                                              "share_prefixes", "extractor"};
  for (const auto& [key, value] : json.items()) {
    if (!known.count(key)) Bad(source, "unknown key '" + key + "'");
  }
  FarmConfig c;
  if (json.contains("samples")) c.samples = GetInt(json, "samples", source);
  if (json.contains("runs")) c.runs = GetInt(json, "runs", source);
  if (json.contains("k0")) c.k0 = GetInt(json, "k0", source);
  if (json.contains("k1")) c.k1 = GetInt(json, "k1", source);
  if (json.contains("thresholds")) c.thresholds = Get<std::vector<double>>(json, "thresholds", source);
  if (json.contains("sigma_a")) c.sigma_a = Get<double>(json, "sigma_a", source);
  if (json.contains("sigma_r")) c.sigma_r = Get<double>(json, "sigma_r", source);
  if (json.contains("noise")) c.noise = Get<std::string>(json, "noise", source);
  if (json.contains("lambda") && !json.at("lambda").is_null()) c.lambda = Get<double>(json, "lambda", source);
  if (json.contains("seed")) {
    const nlohmann::json& seed = json.at("seed");
    // Any 64-bit seed: above 2^63 only as an unsigned integer; GetWhole refuses -1 and 0.5.
    c.seed = seed.is_number_unsigned() ? seed.get<uint64_t>()
                                       : static_cast<uint64_t>(GetWhole(json, "seed", source, 0, std::numeric_limits<long long>::max()));
  }
  if (json.contains("mode")) c.mode = Get<std::string>(json, "mode", source);
  if (json.contains("run_timeout")) c.run_timeout = Get<double>(json, "run_timeout", source);
  if (json.contains("retries")) c.retries = GetInt(json, "retries", source);
  if (json.contains("features")) c.features = GetInt(json, "features", source);
  if (json.contains("lost")) c.lost = Get<std::string>(json, "lost", source);
  if (json.contains("extractor")) c.extractor = Get<std::string>(json, "extractor", source);
  if (json.contains("label_min_runs")) c.label_min_runs = Get<bool>(json, "label_min_runs", source);
  if (json.contains("method")) c.method = Get<std::string>(json, "method", source);
  if (json.contains("refine_budget") && !json.at("refine_budget").is_null()) {
    c.refine_budget = GetInt(json, "refine_budget", source);
  }
  if (json.contains("eval_runs") && !json.at("eval_runs").is_null()) {
    c.eval_runs = GetInt(json, "eval_runs", source);
  }
  if (json.contains("max_planned_runs")) {
    c.max_planned_runs = GetWhole(json, "max_planned_runs", source, 1, std::numeric_limits<long long>::max());
  }
  if (json.contains("share_prefixes")) c.share_prefixes = Get<bool>(json, "share_prefixes", source);
  if (json.contains("max_failure_rate")) {
    c.max_failure_rate = Get<double>(json, "max_failure_rate", source);
  }
  if (json.contains("backend")) ReadBackend(json.at("backend"), source, c);
  try {
    c.Check();
  } catch (const std::invalid_argument& e) {
    Bad(source, e.what());
  }
  return c;
}

FarmConfig FarmConfig::FromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open config");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Strict: one JSON value and nothing after it, and no key twice in an object (nlohmann would
  // keep the last one without a word).
  std::vector<std::set<std::string>> keys;  // of each open object
  const auto refuse_duplicates = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    if (event == nlohmann::json::parse_event_t::object_start) keys.emplace_back();
    if (event == nlohmann::json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == nlohmann::json::parse_event_t::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second) {
      throw std::invalid_argument(path + ": the key '" + parsed.get<std::string>() + "' appears twice");
    }
    return true;
  };
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text, refuse_duplicates);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(path + ": not valid JSON: " + e.what());
  }
  return FromJson(json, path);
}

nlohmann::json FarmConfig::ToJson() const {
  nlohmann::json j = {{"samples", samples}, {"runs", runs},           {"k0", k0},
                      {"k1", k1},           {"thresholds", thresholds}, {"sigma_a", sigma_a},
                      {"sigma_r", sigma_r}, {"seed", seed},           {"run_timeout", run_timeout},
                      {"retries", retries}, {"features", features}, {"lost", lost},
                      {"label_min_runs", label_min_runs}, {"max_failure_rate", max_failure_rate}};
  j["lambda"] = lambda ? nlohmann::json(*lambda) : nlohmann::json(nullptr);
  j["mode"] = mode;
  j["method"] = method;
  j["refine_budget"] = refine_budget ? nlohmann::json(*refine_budget) : nlohmann::json(nullptr);
  j["eval_runs"] = eval_runs ? nlohmann::json(*eval_runs) : nlohmann::json(nullptr);
  // It changes no result: Hash leaves it out, so raising it never invalidates a database.
  j["max_planned_runs"] = max_planned_runs;
  if (!share_prefixes) j["share_prefixes"] = false;  // the same: left out of the hash
  // Only when not the default: configs (and their hashes) from before the key stay what they were.
  if (extractor != "pool") j["extractor"] = extractor;
  // Only when measured: orbvo's configs (and their hashes) stay what they were.
  if (Noise() == "runs") j["noise"] = "runs";
  if (backend == "orbvo") {
    j["backend"] = "orbvo";
  } else {
    j["backend"] = {{"type", backend},
                    {"command", command.command},
                    {"trajectory_format", command.trajectory_format},
                    {"mask_margin", command.mask_margin}};
    // Only when set: configs (and their hashes) from before the key stay what they were. It is
    // part of the hash because a SLAM with threads of its own may track differently unslept.
    if (command.time_scale != 1.0) j["backend"]["time_scale"] = command.time_scale;
    if (command.mask_files) j["backend"]["mask_files"] = true;  // the same: only when set
  }
  return j;
}

// At least the runs a sequence of one class plans with this config: samples, baselines, a
// candidate per threshold, the refinement budget, the held-out evaluation.
long long FarmConfig::PlannedRunsAtLeast() const {
  const long long per_mask = runs;
  return static_cast<long long>(samples) * per_mask + 2 * per_mask +
         static_cast<long long>(thresholds.size()) * per_mask + (method == "refined" ? RefineBudget() : 0) +
         4LL * EvalRuns();
}

void FarmConfig::Check() const {
  if (samples < 2) throw std::invalid_argument("samples must be at least 2");
  if (samples > 1000000) throw std::invalid_argument("samples must be at most 1000000");
  if (runs < 1) throw std::invalid_argument("runs must be at least 1");
  if (runs > 1000) throw std::invalid_argument("runs must be at most 1000");
  if (k0 < 1 || k1 < 1) throw std::invalid_argument("k0 and k1 must be at least 1");
  if (k0 > 1000000 || k1 > 1000000) throw std::invalid_argument("k0 and k1 must be at most 1000000 (frames)");
  AggregationOptions aggregation;
  aggregation.noise = {sigma_a, sigma_r};
  aggregation.thresholds = thresholds;
  aggregation.Check();
  if (!noise.empty() && noise != "fixed" && noise != "runs") {
    throw std::invalid_argument("noise must be \"fixed\" or \"runs\", got '" + noise + "'");
  }
  if (lambda && !(*lambda > 0 && std::isfinite(*lambda))) throw std::invalid_argument("lambda must be > 0");
  if (backend != "orbvo" && backend != "command" && backend != "server") {
    throw std::invalid_argument("backend must be \"orbvo\", \"command\" or \"server\", got '" + backend + "'");
  }
  if (backend != "orbvo" && command.command.empty()) {
    throw std::invalid_argument("the " + backend + " backend needs 'command'");
  }
  if (!(command.time_scale >= 1.0) || !std::isfinite(command.time_scale)) {
    throw std::invalid_argument("backend.time_scale must be >= 1");
  }
  if (command.trajectory_format != "tum" && command.trajectory_format != "kitti") {
    throw std::invalid_argument("backend.trajectory_format must be tum or kitti");
  }
  if (!mode.empty() && mode != "rgbd" && mode != "stereo" && mode != "mono") {
    throw std::invalid_argument("mode must be rgbd, stereo or mono");
  }
  if (!(run_timeout > 0)) throw std::invalid_argument("run_timeout must be > 0 seconds");
  if (retries < 0 || retries > 100) throw std::invalid_argument("retries must be in 0..100");
  if (features < 50 || features > 100000) throw std::invalid_argument("features must be in 50..100000");
  if (command.mask_margin < 0 || command.mask_margin > 1000) {
    throw std::invalid_argument("backend.mask_margin must be in 0..1000 pixels");
  }
  ParseLostRule(lost);  // throws for a rule orbvo does not have
  ParseExtractor(extractor);  // the same for a front end
  if (method != "paper" && method != "joint" && method != "refined") {
    throw std::invalid_argument("method must be \"paper\", \"joint\" or \"refined\", got '" +
                                method + "'");
  }
  if (refine_budget && *refine_budget < 0) throw std::invalid_argument("refine_budget must be >= 0");
  if (refine_budget && *refine_budget > 100000000) throw std::invalid_argument("refine_budget must be at most 100000000");
  if (eval_runs && (*eval_runs < 1 || *eval_runs > 1000)) throw std::invalid_argument("eval_runs must be in 1..1000");
  if (max_planned_runs < 1) throw std::invalid_argument("max_planned_runs must be at least 1");
  if (PlannedRunsAtLeast() > max_planned_runs) {
    throw std::invalid_argument("this config plans at least " + std::to_string(PlannedRunsAtLeast()) +
                                " SLAM runs per sequence, more than max_planned_runs " +
                                std::to_string(max_planned_runs) +
                                " (the paper's scale is ~4,300); set max_planned_runs to at least that to go ahead");
  }
  if (!(max_failure_rate >= 0 && max_failure_rate <= 1)) {
    throw std::invalid_argument("max_failure_rate must be in [0, 1]");
  }
}

std::string FarmConfig::Hash() const { return Hash(kOrbvoResultsVersion); }

std::string FarmConfig::Hash(int orbvo_results_version) const {
  // orbvo's runs change with its code, not only with the config: its results version too.
  const std::string orbvo =
      backend == "orbvo" ? "orbvo-results-" + std::to_string(orbvo_results_version) + "|" : "";
  char text[17];
  std::snprintf(text, sizeof text, "%016llx",
                static_cast<unsigned long long>(StableHash(kConfigFormat + orbvo + [&] {
                  nlohmann::json j = ToJson();
                  j.erase("max_planned_runs");
                  j.erase("share_prefixes");
                  return j.dump();
                }())));
  return text;
}

}  // namespace maskfarm
