#include "annotator/file_digests.h"

#include "core/atomic_file.h"
#include "core/content_hash.h"

#include <sys/stat.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace maskfarm {

namespace {

constexpr const char* kMemoHeader = "maskfarm-file-digests 1";

int64_t Nanoseconds(const timespec& t) { return int64_t{t.tv_sec} * 1000000000 + t.tv_nsec; }

int64_t NowNanoseconds() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

FileDigests::FileDigests(std::string memo_path, double racy_seconds)
    : memo_path_(std::move(memo_path)), racy_seconds_(racy_seconds) {
  if (memo_path_.empty()) return;
  std::ifstream in(memo_path_);
  std::string line;
  if (!std::getline(in, line) || line != kMemoHeader) return;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    Entry e;
    std::string path;
    if (!(fields >> std::hex >> e.digest >> std::dec >> e.size >> e.mtime_ns >> e.ctime_ns >> e.inode)) {
      entries_.clear();  // a torn or foreign memo: trust none of it
      return;
    }
    fields.get();  // the one space before the path, which may itself hold spaces
    std::getline(fields, path);
    entries_[path] = e;
  }
}

bool FileDigests::Stat(const std::string& path, Entry& entry) {
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) return false;
  entry.size = s.st_size;
  entry.mtime_ns = Nanoseconds(s.st_mtim);
  entry.ctime_ns = Nanoseconds(s.st_ctim);
  entry.inode = s.st_ino;
  return true;
}

std::vector<uint64_t> FileDigests::Of(const std::vector<std::string>& files) {
  std::vector<Entry> now(files.size());
  std::vector<char> read(files.size(), 0);
  for (size_t i = 0; i < files.size(); ++i) {
    if (files[i].empty()) continue;
    const auto known = entries_.find(files[i]);
    read[i] = !Stat(files[i], now[i]) || known == entries_.end() || !(known->second == now[i]);
    if (!read[i]) now[i].digest = known->second.digest;
  }
  const int64_t racy_after = NowNanoseconds() - static_cast<int64_t>(racy_seconds_ * 1e9);
  tbb::parallel_for(size_t{0}, files.size(), [&](size_t i) {
    if (!read[i]) return;
    ContentHash hash;
    hash.AddFile(files[i]);  // throws for a missing or unreadable file
    now[i].digest = hash.Digest();
  });
  std::vector<uint64_t> digests(files.size(), 0);
  for (size_t i = 0; i < files.size(); ++i) {
    if (files[i].empty()) continue;
    digests[i] = now[i].digest;
    if (!read[i]) continue;
    ++files_read_;
    if (now[i].mtime_ns < racy_after && now[i].ctime_ns < racy_after) {
      entries_[files[i]] = now[i];
      changed_ = true;
    } else if (entries_.erase(files[i]) > 0) {
      changed_ = true;
    }
  }
  return digests;
}

void FileDigests::Save() const {
  if (memo_path_.empty() || !changed_) return;
  std::ostringstream out;
  out << kMemoHeader << "\n";
  for (const auto& [path, e] : entries_) {
    out << std::hex << e.digest << std::dec << " " << e.size << " " << e.mtime_ns << " " << e.ctime_ns
        << " " << e.inode << " " << path << "\n";
  }
  try {
    std::filesystem::create_directories(std::filesystem::path(memo_path_).parent_path());
    WriteFileAtomically(memo_path_, out.str());
  } catch (const std::exception&) {
  }
}

}  // namespace maskfarm
