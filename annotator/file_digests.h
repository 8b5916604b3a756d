#pragma once
// Content digests of input files, remembered by their stat, as git's index remembers them: a
// process that starts again on the same dataset (every shard and step of a Slurm chain, every
// resumed job) does not read the whole dataset again to tell that nothing changed.
//
// A file is read again when its size, mtime, ctime or inode differ from the memo's. ctime cannot
// be set back from user space, so a rewrite that restores the mtime is still seen. An entry
// whose mtime or ctime is within kRacySeconds of the hashing is not kept (a write in the same
// clock tick as the read would otherwise go unseen; and clocks on shared file systems differ).

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace maskfarm {

class FileDigests {
 public:
  static constexpr double kRacySeconds = 10;

  // Loads the memo at `memo_path` if there is one (an unreadable or foreign one counts as empty);
  // an empty path: no memo. `racy_seconds`: kRacySeconds (tests set 0).
  explicit FileDigests(std::string memo_path, double racy_seconds = kRacySeconds);

  // The ContentHash digest of each file (0 for an empty path), in parallel; files whose stat
  // matches the memo are not read. Throws std::runtime_error naming a file that cannot be read.
  std::vector<uint64_t> Of(const std::vector<std::string>& files);

  // Writes the memo (whole, then renamed) if anything changed; a memo that cannot be written is
  // no error (the next process hashes again).
  void Save() const;

  long FilesRead() const { return files_read_; }

 private:
  struct Entry {
    uint64_t digest = 0;
    int64_t size = 0, mtime_ns = 0, ctime_ns = 0;
    uint64_t inode = 0;
    bool operator==(const Entry& o) const {
      return size == o.size && mtime_ns == o.mtime_ns && ctime_ns == o.ctime_ns && inode == o.inode;
    }
  };
  static bool Stat(const std::string& path, Entry& entry);

  std::string memo_path_;
  double racy_seconds_;
  std::unordered_map<std::string, Entry> entries_;
  bool changed_ = false;
  long files_read_ = 0;
};

}  // namespace maskfarm
