#pragma once
// The Database class owns every SQL statement of maskfarm (schema: docs/database.md).

#include "db/records.h"

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

struct sqlite3;

namespace maskfarm {

class Database {
 public:
  // Bumped whenever the schema changes; a file written by another version is refused.
  // Older files (versions 1, 2) are upgraded when opened for writing, read as they are otherwise.
  static constexpr int kSchemaVersion = 3;

  // kReadOnly: no change is possible, the file may be on a read-only file system, and no -wal or
  // -shm file is left behind (database.cc says how). kSnapshot: read-only, of a file nothing
  // writes meanwhile (SQLite's immutable=1): no locks and no -shm file, so that many nodes can
  // read one database on a shared file system.
  enum class Mode { kReadWrite, kReadOnly, kSnapshot };

  // Opens or creates `path` (WAL, synchronous=NORMAL); an empty file is a new database (what a
  // job that died at creation, or a full disk, leaves). Read-only refuses a missing or empty
  // file. Throws std::runtime_error naming the file: a folder, unreadable, not a database, or
  // another schema version.
  explicit Database(const std::string& path, Mode mode = Mode::kReadWrite);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // True for a missing or empty file: nothing recorded there.
  static bool IsNew(const std::string& path);

  const std::string& Path() const { return path_; }
  int SchemaVersion() const;

  // Runs `body` inside BEGIN IMMEDIATE ... COMMIT; any exception rolls back and is rethrown, so
  // a failed command leaves the file as it was.
  void Transaction(const std::function<void()>& body);
  bool IntegrityOk() const;

  // Settings of the whole file (the meta table), e.g. "dataset_root".
  void PutMeta(const std::string& key, const std::string& value);
  std::optional<std::string> FindMeta(const std::string& key) const;

  // Sequences.
  void PutSequence(const SequenceRecord& record);
  std::optional<SequenceRecord> FindSequence(const std::string& name) const;
  std::vector<SequenceRecord> Sequences() const;
  void SetStage(const std::string& sequence, SequenceStage stage);
  // Empty: the sequence has not failed (or is being tried again).
  void SetFailure(const std::string& sequence, const std::string& failure);
  // Sequences a job refused (maskfarm check's verdict), so that status can say why; a later
  // job that finds the sequence usable deletes the row.
  void PutSkipped(const SkippedRecord& record);
  void DeleteSkipped(const std::string& name);
  std::vector<SkippedRecord> Skipped() const;
  // Removes a sequence and everything recorded for it.
  void DeleteSequence(const std::string& sequence);

  // Samples.
  void PutSample(const SampleRecord& record);
  std::vector<SampleRecord> Samples(const std::string& sequence) const;

  // Runs: one row per (sequence, kind, item, repetition).
  void PutRun(const RunRecord& record);
  std::vector<RunRecord> Runs(const std::string& sequence) const;
  using RunKey = std::tuple<RunKind, std::string, int>;
  std::set<RunKey> RunKeys(const std::string& sequence) const;

  // Aggregation.
  void PutRColumn(const RColumnRecord& record);
  std::vector<RColumnRecord> RColumns(const std::string& sequence) const;
  void PutCandidate(const CandidateRecord& record);
  std::vector<CandidateRecord> Candidates(const std::string& sequence) const;
  void PutLabel(const LabelRecord& record);
  std::optional<LabelRecord> FindLabel(const std::string& sequence) const;

  // Row counts per table, for checks that a failed command changed nothing.
  std::vector<std::pair<std::string, long>> RowCounts() const;

 private:
  void Execute(const std::string& sql) const;
  void CreateSchema();
  void Migrate(int version);

  std::string path_;
  sqlite3* handle_ = nullptr;
};

}  // namespace maskfarm
