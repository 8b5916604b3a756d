#include "db/database.h"

#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <unistd.h>

namespace maskfarm {

namespace {

// SQLite's message, with what it usually means for I/O failures.
std::string ErrorText(sqlite3* db, const char* message = nullptr) {
  std::string text = message ? message : sqlite3_errmsg(db);
  const int code = sqlite3_extended_errcode(db) & 0xff;
  if (code == SQLITE_FULL) text += " (the disk is full)";
  if (code == SQLITE_IOERR) text += " (disk full, or the file system is read-only or failing)";
  if (code == SQLITE_READONLY) text += " (the file or its folder is read-only)";
  return text;
}

// A prepared statement: binds by position (1-based), steps, reads columns; finalised on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& path, const char* sql) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql, -1, &statement_, nullptr) != SQLITE_OK) Fail();
  }
  ~Statement() { sqlite3_finalize(statement_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, const std::string& v) {
    Check(sqlite3_bind_text(statement_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& Bind(int i, long long v) {
    Check(sqlite3_bind_int64(statement_, i, v));
    return *this;
  }
  Statement& Bind(int i, int v) { return Bind(i, static_cast<long long>(v)); }
  Statement& Bind(int i, double v) {
    Check(sqlite3_bind_double(statement_, i, v));
    return *this;
  }
  Statement& Bind(int i, const std::optional<double>& v) {
    if (v) return Bind(i, *v);
    Check(sqlite3_bind_null(statement_, i));
    return *this;
  }
  Statement& Bind(int i, const std::vector<double>& v) {
    Check(sqlite3_bind_blob(statement_, i, v.data(), static_cast<int>(v.size() * sizeof(double)),
                            SQLITE_TRANSIENT));
    return *this;
  }

  bool Step() {
    const int rc = sqlite3_step(statement_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail();
  }
  void Run() {
    while (Step()) {
    }
  }

  std::string Text(int c) const {
    const auto* p = sqlite3_column_text(statement_, c);
    return p ? std::string(reinterpret_cast<const char*>(p)) : std::string();
  }
  long long Int(int c) const { return sqlite3_column_int64(statement_, c); }
  int Columns() const { return sqlite3_column_count(statement_); }
  double Real(int c) const { return sqlite3_column_double(statement_, c); }
  std::optional<double> OptionalReal(int c) const {
    if (sqlite3_column_type(statement_, c) == SQLITE_NULL) return std::nullopt;
    return Real(c);
  }
  std::vector<double> Doubles(int c) const {
    const auto bytes = static_cast<size_t>(sqlite3_column_bytes(statement_, c));
    std::vector<double> v(bytes / sizeof(double));
    if (bytes) std::memcpy(v.data(), sqlite3_column_blob(statement_, c), v.size() * sizeof(double));
    return v;
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) Fail();
  }
  [[noreturn]] void Fail() const {
    throw std::runtime_error(path_ + ": " + ErrorText(db_));
  }
  sqlite3* db_;
  const std::string& path_;
  sqlite3_stmt* statement_ = nullptr;
};

std::string ToJson(const std::vector<std::string>& v) { return nlohmann::json(v).dump(); }
std::string ToJson(const std::vector<double>& v) { return nlohmann::json(v).dump(); }
std::string ToJson(const std::vector<int>& v) { return nlohmann::json(v).dump(); }
template <typename T>
std::vector<T> FromJson(const std::string& text) {
  return text.empty() ? std::vector<T>{} : nlohmann::json::parse(text).get<std::vector<T>>();
}

const char* kSchema = R"SQL(
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE sequences (
  name TEXT PRIMARY KEY, root TEXT NOT NULL, layout TEXT NOT NULL, frames INTEGER NOT NULL,
  classes TEXT NOT NULL, stamps BLOB NOT NULL, images TEXT NOT NULL,
  config TEXT NOT NULL, config_hash TEXT NOT NULL, data_hash TEXT NOT NULL, stage TEXT NOT NULL,
  failure TEXT NOT NULL DEFAULT '', dataset_root TEXT NOT NULL DEFAULT '',
  list_lines TEXT NOT NULL DEFAULT '');
CREATE TABLE skipped (name TEXT PRIMARY KEY, dataset_root TEXT NOT NULL, reason TEXT NOT NULL);
CREATE TABLE samples (
  sequence TEXT NOT NULL REFERENCES sequences(name), idx INTEGER NOT NULL, mask TEXT NOT NULL,
  PRIMARY KEY (sequence, idx));
CREATE TABLE runs (
  sequence TEXT NOT NULL REFERENCES sequences(name), kind TEXT NOT NULL, item TEXT NOT NULL,
  repetition INTEGER NOT NULL, seed INTEGER NOT NULL, status TEXT NOT NULL,
  exit_code INTEGER NOT NULL, stderr_tail TEXT NOT NULL, attempts INTEGER NOT NULL,
  frames INTEGER NOT NULL, tracked INTEGER NOT NULL, tracking_rate REAL NOT NULL,
  ate_rmse REAL, usm REAL, score REAL NOT NULL, seconds REAL NOT NULL,
  PRIMARY KEY (sequence, kind, item, repetition));
CREATE TABLE r_columns (
  sequence TEXT NOT NULL REFERENCES sequences(name), class_index INTEGER NOT NULL,
  r BLOB NOT NULL, normalized BLOB NOT NULL, informative INTEGER NOT NULL,
  PRIMARY KEY (sequence, class_index));
CREATE TABLE candidates (
  sequence TEXT NOT NULL REFERENCES sequences(name), class_index INTEGER NOT NULL,
  idx INTEGER NOT NULL, thresholds TEXT NOT NULL, mask_column TEXT NOT NULL,
  masked_frames INTEGER NOT NULL, fallback INTEGER NOT NULL,
  PRIMARY KEY (sequence, class_index, idx));
CREATE TABLE labels (
  sequence TEXT PRIMARY KEY REFERENCES sequences(name), mask TEXT NOT NULL,
  chosen_candidates TEXT NOT NULL, chosen_scores TEXT NOT NULL, lambda REAL NOT NULL,
  selected_mask TEXT NOT NULL DEFAULT '');
)SQL";

// "file:" URI of `path` with immutable=1; every byte outside the unreserved set percent-encoded,
// so that '?', '#' and '%' in a path stay part of it.
std::string ImmutableUri(const std::string& path) {
  std::string uri = "file:";
  for (unsigned char c : std::filesystem::absolute(path).string()) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '_' || c == '-' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", c);
      uri += escaped;
    }
  }
  return uri + "?immutable=1";
}

// How a read-only command opens a database, so that it works on a read-only file system and
// leaves no -wal/-shm file behind (a connection opened with SQLITE_OPEN_READONLY cannot remove
// them when it closes):
//   - file and folder writable: read-write with query_only, so that SQLite refuses any change and
//     the last connection to close removes the -wal and -shm files as usual;
//   - otherwise, with a -wal file present (a job wrote it and did not fold it): read-only, which
//     reads the -wal without creating anything;
//   - otherwise, nothing can change the file through this folder: immutable, no locks, no files.
enum class ReadAccess { kQueryOnly, kReadOnly, kImmutable };

ReadAccess ReadAccessOf(const std::string& path) {
  const std::filesystem::path file = std::filesystem::absolute(path);
  if (::access(file.c_str(), W_OK) == 0 && ::access(file.parent_path().c_str(), W_OK) == 0) {
    return ReadAccess::kQueryOnly;
  }
  return std::filesystem::exists(path + "-wal") ? ReadAccess::kReadOnly : ReadAccess::kImmutable;
}

// sqlite3_open_v2's flags for `mode`, and for the read modes their access.
int OpenFlags(Database::Mode mode, ReadAccess access) {
  if (mode == Database::Mode::kReadWrite) return SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (access == ReadAccess::kQueryOnly) return SQLITE_OPEN_READWRITE;
  if (access == ReadAccess::kReadOnly) return SQLITE_OPEN_READONLY;
  return SQLITE_OPEN_READONLY | SQLITE_OPEN_URI;
}

const char* kTables[] = {"sequences", "samples", "runs", "r_columns", "candidates", "labels"};

}  // namespace

bool Database::IsNew(const std::string& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  return error || size == 0;
}

Database::Database(const std::string& path, Mode mode) : path_(path) {
  if (std::filesystem::is_directory(path)) throw std::runtime_error(path + ": is a folder, not a database file");
  if (mode != Mode::kReadWrite && !std::filesystem::exists(path)) {
    throw std::runtime_error(path + ": no such database");
  }
  if (mode != Mode::kReadWrite && IsNew(path)) {
    throw std::runtime_error(path + ": empty database (nothing recorded yet)");
  }
  // kReadWrite has no read access of its own: it opens (and may create) the file read-write.
  const ReadAccess access = mode == Mode::kSnapshot ? ReadAccess::kImmutable
                            : mode == Mode::kReadOnly ? ReadAccessOf(path)
                                                      : ReadAccess::kQueryOnly;
  const std::string name = access == ReadAccess::kImmutable ? ImmutableUri(path) : path;
  if (sqlite3_open_v2(name.c_str(), &handle_, OpenFlags(mode, access), nullptr) != SQLITE_OK) {
    const std::string message = handle_ ? ErrorText(handle_) : "out of memory";
    sqlite3_close(handle_);
    handle_ = nullptr;
    throw std::runtime_error(path + ": cannot open database: " + message);
  }
  sqlite3_busy_timeout(handle_, 5000);
  try {
    // user_version reads the header: a file that is not SQLite fails here, before any write.
    const int version = SchemaVersion();
    long long tables = 0;
    {
      // Scoped: an unfinished statement holds a read transaction open.
      Statement count(handle_, path_, "SELECT count(*) FROM sqlite_master");
      count.Step();
      tables = count.Int(0);
    }
    if (version == 0 && tables == 0 && mode == Mode::kReadWrite) {
      CreateSchema();
    } else if (version >= 1 && version < kSchemaVersion && mode == Mode::kReadWrite) {
      Migrate(version);
    } else if (!(version == kSchemaVersion || (version >= 1 && version < kSchemaVersion && mode != Mode::kReadWrite))) {
      throw std::runtime_error(path_ + ": database schema version " + std::to_string(version) +
                               ", this maskfarm reads version " + std::to_string(kSchemaVersion));
    }
    if (mode == Mode::kReadWrite) {
      Execute("PRAGMA journal_mode=WAL");
      Execute("PRAGMA synchronous=NORMAL");
    } else if (access == ReadAccess::kQueryOnly) {  // opened read-write by a read mode
      Execute("PRAGMA query_only=1");
    }
    Execute("PRAGMA foreign_keys=ON");
  } catch (...) {
    sqlite3_close(handle_);
    handle_ = nullptr;
    throw;
  }
}

Database::~Database() { sqlite3_close(handle_); }

int Database::SchemaVersion() const {
  Statement s(handle_, path_, "PRAGMA user_version");
  s.Step();
  return static_cast<int>(s.Int(0));
}

void Database::Execute(const std::string& sql) const {
  char* error = nullptr;
  if (sqlite3_exec(handle_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = ErrorText(handle_, error);
    sqlite3_free(error);
    throw std::runtime_error(path_ + ": " + message);
  }
}

// Version 1 had no `failure` and `selected_mask` columns; version 2 no per-sequence dataset root
// (the meta key was every sequence's) and no `skipped` table. Everything else is as it was.
void Database::Migrate(int version) {
  Transaction([&] {
    if (version < 2) {
      Execute("ALTER TABLE sequences ADD COLUMN failure TEXT NOT NULL DEFAULT ''");
      Execute("ALTER TABLE labels ADD COLUMN selected_mask TEXT NOT NULL DEFAULT ''");
    }
    Execute("ALTER TABLE sequences ADD COLUMN dataset_root TEXT NOT NULL DEFAULT ''");
    Execute("ALTER TABLE sequences ADD COLUMN list_lines TEXT NOT NULL DEFAULT ''");
    Execute("CREATE TABLE skipped (name TEXT PRIMARY KEY, dataset_root TEXT NOT NULL, reason TEXT NOT NULL)");
    Execute("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  });
}

void Database::CreateSchema() {
  Transaction([&] {
    Execute(kSchema);
    Execute("INSERT INTO meta VALUES ('created_by', 'maskfarm')");
    Execute("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  });
}

void Database::Transaction(const std::function<void()>& body) {
  Execute("BEGIN IMMEDIATE");
  try {
    body();
    Execute("COMMIT");
  } catch (...) {
    sqlite3_exec(handle_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

bool Database::IntegrityOk() const {
  Statement s(handle_, path_, "PRAGMA integrity_check");
  return s.Step() && s.Text(0) == "ok";
}

void Database::PutSequence(const SequenceRecord& r) {
  Statement s(handle_, path_,
              "INSERT OR REPLACE INTO sequences VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, r.name).Bind(2, r.root).Bind(3, r.layout).Bind(4, r.frames).Bind(5, ToJson(r.classes));
  s.Bind(6, r.stamps).Bind(7, ToJson(r.images)).Bind(8, r.config_json).Bind(9, r.config_hash);
  s.Bind(10, r.data_hash).Bind(11, SequenceStageName(r.stage)).Bind(12, r.failure).Bind(13, r.dataset_root);
  s.Bind(14, ToJson(r.list_lines));
  s.Run();
}

namespace {

SequenceRecord ReadSequenceRow(const Statement& s) {
  SequenceRecord r;
  r.name = s.Text(0);
  r.root = s.Text(1);
  r.layout = s.Text(2);
  r.frames = static_cast<int>(s.Int(3));
  r.classes = FromJson<std::string>(s.Text(4));
  r.stamps = s.Doubles(5);
  r.images = FromJson<std::string>(s.Text(6));
  r.config_json = s.Text(7);
  r.config_hash = s.Text(8);
  r.data_hash = s.Text(9);
  r.stage = ParseSequenceStage(s.Text(10));
  if (s.Columns() > 11) r.failure = s.Text(11);  // a version 1 file, read-only, has no failure
  if (s.Columns() > 12) r.dataset_root = s.Text(12);  // nor has version 2 a dataset root
  if (s.Columns() > 13) r.list_lines = FromJson<int>(s.Text(13));
  return r;
}

}  // namespace

std::optional<SequenceRecord> Database::FindSequence(const std::string& name) const {
  Statement s(handle_, path_, "SELECT * FROM sequences WHERE name = ?");
  s.Bind(1, name);
  if (!s.Step()) return std::nullopt;
  return ReadSequenceRow(s);
}

std::vector<SequenceRecord> Database::Sequences() const {
  Statement s(handle_, path_, "SELECT * FROM sequences ORDER BY name");
  std::vector<SequenceRecord> out;
  while (s.Step()) out.push_back(ReadSequenceRow(s));
  return out;
}

void Database::SetStage(const std::string& sequence, SequenceStage stage) {
  Statement s(handle_, path_, "UPDATE sequences SET stage = ? WHERE name = ?");
  s.Bind(1, SequenceStageName(stage)).Bind(2, sequence);
  s.Run();
}

void Database::SetFailure(const std::string& sequence, const std::string& failure) {
  Statement s(handle_, path_, "UPDATE sequences SET failure = ? WHERE name = ?");
  s.Bind(1, failure).Bind(2, sequence);
  s.Run();
}

void Database::PutSkipped(const SkippedRecord& r) {
  Statement s(handle_, path_, "INSERT OR REPLACE INTO skipped VALUES (?, ?, ?)");
  s.Bind(1, r.name).Bind(2, r.dataset_root).Bind(3, r.reason);
  s.Run();
}

void Database::DeleteSkipped(const std::string& name) {
  Statement s(handle_, path_, "DELETE FROM skipped WHERE name = ?");
  s.Bind(1, name);
  s.Run();
}

std::vector<SkippedRecord> Database::Skipped() const {
  std::vector<SkippedRecord> out;
  {
    Statement exists(handle_, path_, "SELECT count(*) FROM sqlite_master WHERE name = 'skipped'");
    exists.Step();
    if (exists.Int(0) == 0) return out;  // a version 1 or 2 file, read-only
  }
  Statement s(handle_, path_, "SELECT name, dataset_root, reason FROM skipped ORDER BY name");
  while (s.Step()) out.push_back({s.Text(0), s.Text(1), s.Text(2)});
  return out;
}

void Database::DeleteSequence(const std::string& sequence) {
  Transaction([&] {
    for (const char* table : {"labels", "candidates", "r_columns", "runs", "samples"}) {
      Statement s(handle_, path_, (std::string("DELETE FROM ") + table + " WHERE sequence = ?").c_str());
      s.Bind(1, sequence);
      s.Run();
    }
    Statement s(handle_, path_, "DELETE FROM sequences WHERE name = ?");
    s.Bind(1, sequence);
    s.Run();
  });
}

void Database::PutSample(const SampleRecord& r) {
  Statement s(handle_, path_, "INSERT OR REPLACE INTO samples VALUES (?, ?, ?)");
  s.Bind(1, r.sequence).Bind(2, r.index).Bind(3, r.mask);
  s.Run();
}

std::vector<SampleRecord> Database::Samples(const std::string& sequence) const {
  Statement s(handle_, path_, "SELECT sequence, idx, mask FROM samples WHERE sequence = ? ORDER BY idx");
  s.Bind(1, sequence);
  std::vector<SampleRecord> out;
  while (s.Step()) out.push_back({s.Text(0), static_cast<int>(s.Int(1)), s.Text(2)});
  return out;
}

void Database::PutRun(const RunRecord& r) {
  Statement s(handle_, path_,
              "INSERT OR REPLACE INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, r.sequence).Bind(2, RunKindName(r.kind)).Bind(3, r.item).Bind(4, r.repetition);
  s.Bind(5, static_cast<long long>(r.seed)).Bind(6, RunStatusName(r.status)).Bind(7, r.exit_code);
  s.Bind(8, r.stderr_tail).Bind(9, r.attempts).Bind(10, r.frames).Bind(11, r.tracked);
  s.Bind(12, r.tracking_rate).Bind(13, r.ate_rmse).Bind(14, r.usm).Bind(15, r.score);
  s.Bind(16, r.seconds);
  s.Run();
}

std::vector<RunRecord> Database::Runs(const std::string& sequence) const {
  Statement s(handle_, path_, "SELECT * FROM runs WHERE sequence = ? ORDER BY kind, item, repetition");
  s.Bind(1, sequence);
  std::vector<RunRecord> out;
  while (s.Step()) {
    RunRecord r;
    r.sequence = s.Text(0);
    r.kind = ParseRunKind(s.Text(1));
    r.item = s.Text(2);
    r.repetition = static_cast<int>(s.Int(3));
    r.seed = static_cast<unsigned long long>(s.Int(4));
    r.status = ParseRunStatus(s.Text(5));
    r.exit_code = static_cast<int>(s.Int(6));
    r.stderr_tail = s.Text(7);
    r.attempts = static_cast<int>(s.Int(8));
    r.frames = static_cast<int>(s.Int(9));
    r.tracked = static_cast<int>(s.Int(10));
    r.tracking_rate = s.Real(11);
    r.ate_rmse = s.OptionalReal(12);
    r.usm = s.OptionalReal(13);
    r.score = s.Real(14);
    r.seconds = s.Real(15);
    out.push_back(r);
  }
  return out;
}

std::set<Database::RunKey> Database::RunKeys(const std::string& sequence) const {
  Statement s(handle_, path_, "SELECT kind, item, repetition FROM runs WHERE sequence = ?");
  s.Bind(1, sequence);
  std::set<RunKey> keys;
  while (s.Step()) keys.emplace(ParseRunKind(s.Text(0)), s.Text(1), static_cast<int>(s.Int(2)));
  return keys;
}

void Database::PutRColumn(const RColumnRecord& r) {
  Statement s(handle_, path_, "INSERT OR REPLACE INTO r_columns VALUES (?, ?, ?, ?, ?)");
  s.Bind(1, r.sequence).Bind(2, r.class_index).Bind(3, r.r).Bind(4, r.normalized);
  s.Bind(5, r.informative ? 1 : 0);
  s.Run();
}

std::vector<RColumnRecord> Database::RColumns(const std::string& sequence) const {
  Statement s(handle_, path_, "SELECT * FROM r_columns WHERE sequence = ? ORDER BY class_index");
  s.Bind(1, sequence);
  std::vector<RColumnRecord> out;
  while (s.Step()) {
    out.push_back({s.Text(0), static_cast<int>(s.Int(1)), s.Doubles(2), s.Doubles(3), s.Int(4) != 0});
  }
  return out;
}

void Database::PutCandidate(const CandidateRecord& r) {
  Statement s(handle_, path_, "INSERT OR REPLACE INTO candidates VALUES (?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, r.sequence).Bind(2, r.class_index).Bind(3, r.index).Bind(4, ToJson(r.thresholds));
  s.Bind(5, r.column).Bind(6, r.masked_frames).Bind(7, r.fallback ? 1 : 0);
  s.Run();
}

std::vector<CandidateRecord> Database::Candidates(const std::string& sequence) const {
  Statement s(handle_, path_,
              "SELECT * FROM candidates WHERE sequence = ? ORDER BY class_index, idx");
  s.Bind(1, sequence);
  std::vector<CandidateRecord> out;
  while (s.Step()) {
    out.push_back({s.Text(0), static_cast<int>(s.Int(1)), static_cast<int>(s.Int(2)),
                   FromJson<double>(s.Text(3)), s.Text(4), static_cast<int>(s.Int(5)), s.Int(6) != 0});
  }
  return out;
}

void Database::PutLabel(const LabelRecord& r) {
  Statement s(handle_, path_, "INSERT OR REPLACE INTO labels VALUES (?, ?, ?, ?, ?, ?)");
  s.Bind(1, r.sequence).Bind(2, r.mask).Bind(3, ToJson(r.chosen_candidates));
  s.Bind(4, ToJson(r.chosen_scores)).Bind(5, r.lambda).Bind(6, r.selected_mask);
  s.Run();
}

void Database::PutMeta(const std::string& key, const std::string& value) {
  Statement s(handle_, path_, "INSERT OR REPLACE INTO meta VALUES (?, ?)");
  s.Bind(1, key).Bind(2, value);
  s.Run();
}

std::optional<std::string> Database::FindMeta(const std::string& key) const {
  Statement s(handle_, path_, "SELECT value FROM meta WHERE key = ?");
  s.Bind(1, key);
  if (!s.Step()) return std::nullopt;
  return s.Text(0);
}

std::optional<LabelRecord> Database::FindLabel(const std::string& sequence) const {
  Statement s(handle_, path_, "SELECT * FROM labels WHERE sequence = ?");
  s.Bind(1, sequence);
  if (!s.Step()) return std::nullopt;
  return LabelRecord{s.Text(0), s.Text(1), FromJson<int>(s.Text(2)), FromJson<double>(s.Text(3)),
                     s.Real(4), s.Columns() > 5 ? s.Text(5) : std::string()};
}

std::vector<std::pair<std::string, long>> Database::RowCounts() const {
  std::vector<std::pair<std::string, long>> counts;
  for (const char* table : kTables) {
    Statement s(handle_, path_, (std::string("SELECT count(*) FROM ") + table).c_str());
    s.Step();
    counts.emplace_back(table, static_cast<long>(s.Int(0)));
  }
  return counts;
}

}  // namespace maskfarm
