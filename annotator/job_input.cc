#include "annotator/job_input.h"

#include "core/usage_error.h"
#include "dataset/sequence_reader.h"
#include "db/database.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace maskfarm {

namespace {

// What differs between two config JSON objects, for a message a person can act on.
std::string ConfigDifference(const std::string& recorded, const std::string& current) {
  const auto a = nlohmann::json::parse(recorded), b = nlohmann::json::parse(current);
  std::string keys;
  for (const auto& [key, value] : b.items()) {
    if (!a.contains(key) || a.at(key) != value) keys += (keys.empty() ? "" : ", ") + key;
  }
  // The same config hashed otherwise: the code's results changed (orbvo's results version).
  return keys.empty() ? "version of maskfarm, whose runs differ for the same config" : keys;
}

}  // namespace

void CheckRecorded(const Database& db, const PreparedSequence& p, const FarmConfig& config,
                   const std::set<std::string>& redo) {
  const auto record = db.FindSequence(p.sequence.name);
  if (!record || redo.count(p.sequence.name)) return;
  const std::string hint =
      "; give --redo " + p.sequence.name + " to annotate it again from scratch";
  if (record->config_hash != config.Hash()) {
    throw std::runtime_error(
        db.Path() + ": sequence " + p.sequence.name + " was annotated with another " +
        ConfigDifference(record->config_json, config.ToJson().dump()) + hint);
  }
  if (record->data_hash != p.data_hash) {
    throw std::runtime_error(db.Path() + ": the data of sequence " + p.sequence.name +
                             " (its images, masks, ground truth, stamps or calibration) changed since it was annotated" + hint);
  }
}

std::string DatasetRoot(const std::string& dataset) {
  std::filesystem::path root = std::filesystem::absolute(dataset).lexically_normal();
  if (!root.has_filename() && root.has_parent_path()) root = root.parent_path();  // "ds/" -> "ds"
  return root.string();
}

ChosenSequences ChooseSequences(const std::string& dataset, const std::vector<std::string>& names,
                                const std::set<std::string>& redo, const CheckOptions& options) {
  DatasetScan scan = ScanDataset(dataset);
  const std::vector<SequenceCheck> checks = CheckDataset(scan, names, options);
  for (const std::string& name : redo) {
    if (std::none_of(checks.begin(), checks.end(), [&](const SequenceCheck& c) { return c.name == name; })) {
      throw UsageError("--redo " + name + ": " +
                       (names.empty() ? "no sequence of that name in " + dataset : std::string("not among --sequences")));
    }
  }
  ChosenSequences chosen;
  for (const SequenceCheck& check : checks) {
    if (!check.Usable()) {
      chosen.refused.push_back(check);
      continue;
    }
    for (Sequence& s : scan.sequences) {
      if (s.name == check.name) chosen.usable.push_back(std::move(s));
    }
  }
  return chosen;
}

std::vector<PlannedRun> NotRecorded(std::vector<PlannedRun> planned, const SequenceState& state) {
  const auto done = state.RunKeys();
  planned.erase(std::remove_if(planned.begin(), planned.end(),
                               [&](const PlannedRun& run) { return done.count(run.Key()) > 0; }),
                planned.end());
  return planned;
}

}  // namespace maskfarm
