// The stat-keyed memo of file digests behind DataHash: files unchanged are not read again, and no
// change of content goes unseen (a rewrite that keeps size and mtime included).
#include "annotator/file_digests.h"
#include "core/content_hash.h"

#include <catch2/catch.hpp>
#include <fcntl.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using maskfarm::FileDigests;

namespace {

void Write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

uint64_t Digest(const std::string& text) {
  maskfarm::ContentHash hash;
  hash.Add(text);
  return hash.Digest();
}

}  // namespace

TEST_CASE("file digests: a memo spares the reads of unchanged files and sees every change", "[data]") {
  const fs::path dir = fs::temp_directory_path() / "maskfarm_file_digests_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string a = (dir / "a.png").string(), b = (dir / "b with space.png").string();
  const std::string memo = (dir / "memo" / "digests.txt").string();
  Write(a, "frame a");
  Write(b, "frame b");
  const std::vector<std::string> files = {a, "", b};
  {
    FileDigests digests(memo, 0);
    REQUIRE(digests.Of(files) == std::vector<uint64_t>{Digest("frame a"), 0, Digest("frame b")});
    REQUIRE(digests.FilesRead() == 2);
    digests.Save();
  }
  {
    FileDigests digests(memo, 0);
    REQUIRE(digests.Of(files) == std::vector<uint64_t>{Digest("frame a"), 0, Digest("frame b")});
    CHECK(digests.FilesRead() == 0);
  }
  SECTION("same size, mtime put back: ctime still tells") {
    struct stat before {}, after {};
    REQUIRE(::stat(a.c_str(), &before) == 0);
    do {  // until the file system's clock has moved on (its ticks are milliseconds)
      Write(a, "frame A");
      REQUIRE(::stat(a.c_str(), &after) == 0);
    } while (after.st_ctim.tv_sec == before.st_ctim.tv_sec && after.st_ctim.tv_nsec == before.st_ctim.tv_nsec);
    const timespec times[2] = {before.st_atim, before.st_mtim};
    REQUIRE(::utimensat(AT_FDCWD, a.c_str(), times, 0) == 0);
    FileDigests digests(memo, 0);
    CHECK(digests.Of(files)[0] == Digest("frame A"));
    CHECK(digests.FilesRead() == 1);
  }
  SECTION("replaced by another file (a new inode)") {
    Write(dir / "new", "frame b");
    fs::rename(dir / "new", b);
    FileDigests digests(memo, 0);
    CHECK(digests.Of(files)[2] == Digest("frame b"));
    CHECK(digests.FilesRead() == 1);
  }
  SECTION("files written just now are not trusted to the memo") {
    FileDigests fresh((dir / "other.txt").string());  // the default racy window
    fresh.Of(files);
    fresh.Save();
    FileDigests again((dir / "other.txt").string());
    again.Of(files);
    CHECK(again.FilesRead() == 2);
  }
  SECTION("a torn memo is ignored, and a missing file is an error naming it") {
    std::ofstream(memo, std::ios::app) << "zz not a line\n";
    FileDigests digests(memo, 0);
    CHECK(digests.Of(files)[0] == Digest("frame a"));
    CHECK(digests.FilesRead() == 2);
    fs::remove(b);
    REQUIRE_THROWS_WITH(digests.Of(files), Catch::Contains(b) && Catch::Contains("cannot read"));
  }
  fs::remove_all(dir);
}
