#pragma once
// The farm tests' scratch dataset folders and database fingerprints (shared by the farm, shard
// and Slurm tests).

#include "db/database.h"
#include "test_data.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace maskfarm_test {

using namespace maskfarm;
namespace fs = std::filesystem;

// A scratch folder with a dataset of the given small sequences (symlinked) and a config.
struct FarmDir {
  fs::path root;
  explicit FarmDir(const std::string& name, const std::vector<std::string>& scenarios,
                   const std::string& config) {
    root = fs::temp_directory_path() / "maskfarm_farm_test" / name;
    fs::remove_all(root);
    fs::create_directories(root / "dataset");
    for (const auto& s : scenarios) fs::create_directory_symlink(SmallSequence(s), root / "dataset" / s);
    std::ofstream(root / "farm.json") << config;
  }
  std::string Db(const std::string& name = "labels.sqlite") const { return (root / name).string(); }
  std::string Args(const std::string& db, int jobs = 2) const {
    return "annotate " + (root / "dataset").string() + " --db " + db + " --config " +
           (root / "farm.json").string() + " --jobs " + std::to_string(jobs) + " --quiet";
  }
};

inline const char* kSmallConfig = R"({"samples": 8, "runs": 2, "k0": 10, "k1": 10, "seed": 3})";

// Everything the job decided, to compare two databases: samples, every run's outcome, R,
// candidates, label.
inline std::string Fingerprint(const std::string& path) {
  const Database db(path, Database::Mode::kReadOnly);
  std::string out;
  for (const auto& s : db.Sequences()) {
    out += s.name + " " + SequenceStageName(s.stage) + "\n";
    for (const auto& m : db.Samples(s.name)) out += m.mask + "\n";
    for (const auto& r : db.Runs(s.name)) {
      char line[256];
      std::snprintf(line, sizeof line, "%s %s %d %llu %s %d %.17g\n", RunKindName(r.kind).c_str(),
                    r.item.c_str(), r.repetition, r.seed, RunStatusName(r.status).c_str(), r.tracked, r.score);
      out += line;
    }
    for (const auto& c : db.Candidates(s.name)) out += c.column + "\n";
    if (auto label = db.FindLabel(s.name)) out += label->mask + "\n";
  }
  return out;
}

inline std::vector<std::pair<std::string, long>> Counts(const std::string& path) {
  return Database(path, Database::Mode::kReadOnly).RowCounts();
}

}  // namespace maskfarm_test
