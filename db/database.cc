#include "db/database.h"

#include <sqlite3.h>

#include <stdexcept>

namespace maskfarm {

namespace {

int QueryInt(sqlite3* handle, const char* sql, const std::string& path) {
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(handle, sql, -1, &statement, nullptr) != SQLITE_OK) {
    throw std::runtime_error(path + ": " + sqlite3_errmsg(handle));
  }
  int value = 0;
  const int rc = sqlite3_step(statement);
  if (rc == SQLITE_ROW) value = sqlite3_column_int(statement, 0);
  sqlite3_finalize(statement);
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) {
    throw std::runtime_error(path + ": " + sqlite3_errmsg(handle));
  }
  return value;
}

}  // namespace

Database::Database(const std::string& path) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &handle_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                      nullptr) != SQLITE_OK) {
    const std::string message = handle_ ? sqlite3_errmsg(handle_) : "out of memory";
    sqlite3_close(handle_);
    throw std::runtime_error(path + ": cannot open database: " + message);
  }
  try {
    // user_version reads the header: a file that is not SQLite fails here, before any write.
    const int version = QueryInt(handle_, "PRAGMA user_version", path_);
    const int tables = QueryInt(handle_, "SELECT count(*) FROM sqlite_master", path_);
    if (version == 0 && tables == 0) {
      CreateSchema();
    } else if (version != kSchemaVersion) {
      throw std::runtime_error(path_ + ": database schema version " + std::to_string(version) +
                               ", this maskfarm reads version " +
                               std::to_string(kSchemaVersion));
    }
    Execute("PRAGMA journal_mode=WAL");
    Execute("PRAGMA synchronous=NORMAL");
    Execute("PRAGMA foreign_keys=ON");
  } catch (...) {
    sqlite3_close(handle_);
    handle_ = nullptr;
    throw;
  }
}

Database::~Database() { sqlite3_close(handle_); }

int Database::SchemaVersion() const { return QueryInt(handle_, "PRAGMA user_version", path_); }

void Database::Execute(const std::string& sql) const {
  char* error = nullptr;
  if (sqlite3_exec(handle_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errmsg(handle_);
    sqlite3_free(error);
    throw std::runtime_error(path_ + ": " + message);
  }
}

void Database::CreateSchema() {
  Transaction([&] {
    Execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)");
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
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(handle_, "PRAGMA integrity_check", -1, &statement, nullptr) != SQLITE_OK) {
    return false;
  }
  bool ok = sqlite3_step(statement) == SQLITE_ROW &&
            std::string(reinterpret_cast<const char*>(sqlite3_column_text(statement, 0))) == "ok";
  sqlite3_finalize(statement);
  return ok;
}

}  // namespace maskfarm
