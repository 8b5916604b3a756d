#include "db/database.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using maskfarm::Database;

namespace {

fs::path FreshPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "maskfarm_db_test";
  fs::create_directories(dir);
  const fs::path path = dir / name;
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path.string() + suffix);
  return path;
}

}  // namespace

TEST_CASE("a new database gets the current schema and reopens", "[db]") {
  const fs::path path = FreshPath("new.sqlite");
  {
    Database db(path.string());
    REQUIRE(db.SchemaVersion() == Database::kSchemaVersion);
    REQUIRE(db.IntegrityOk());
  }
  Database again(path.string());
  REQUIRE(again.SchemaVersion() == Database::kSchemaVersion);
}

TEST_CASE("a failed transaction leaves the database as it was", "[db]") {
  const fs::path path = FreshPath("rollback.sqlite");
  Database db(path.string());
  REQUIRE_THROWS_WITH(db.Transaction([] { throw std::runtime_error("boom"); }), "boom");
  REQUIRE(db.IntegrityOk());
  REQUIRE_NOTHROW(db.Transaction([] {}));
}

TEST_CASE("a file that is not a maskfarm database is refused, naming it", "[db]") {
  const fs::path path = FreshPath("garbage.sqlite");
  std::ofstream(path) << "this is not an SQLite file, just some text that is long enough......"
                         "..............................................................";
  REQUIRE_THROWS_WITH(Database(path.string()), Catch::Contains(path.string()));
}
