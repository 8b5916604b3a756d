#pragma once
// The Database class owns every SQL statement of maskfarm. This first version owns the file:
// opening, the schema version, and transactions; the farm's tables join it (docs/database.md).

#include <functional>
#include <string>

struct sqlite3;

namespace maskfarm {

class Database {
 public:
  // Bumped whenever the schema changes; a file written by another version is refused.
  static constexpr int kSchemaVersion = 1;

  // Opens or creates `path` (WAL, synchronous=NORMAL, foreign keys on). Throws
  // std::runtime_error naming the file: unreadable, not a database, or another schema version.
  explicit Database(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::string& Path() const { return path_; }
  int SchemaVersion() const;

  // Runs `body` inside BEGIN IMMEDIATE ... COMMIT; any exception rolls back and is rethrown, so
  // a failed command leaves the file as it was.
  void Transaction(const std::function<void()>& body);

  // PRAGMA integrity_check == "ok".
  bool IntegrityOk() const;

 private:
  void Execute(const std::string& sql) const;
  void CreateSchema();

  std::string path_;
  sqlite3* handle_ = nullptr;
};

}  // namespace maskfarm
