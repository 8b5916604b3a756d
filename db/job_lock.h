#pragma once
// One job at a time per database. Every command that writes a database (annotate, a shard, merge,
// the Slurm planner) holds this lock for as long as it runs: flock(2) on "<database>.lock", taken
// without waiting, so a second job is refused at once, naming the holder. The kernel releases
// the lock when the holding process ends, however it ends, so a SIGKILL never leaves a stale lock;
// the .lock file stays behind and means nothing by itself. On NFS, Linux emulates flock with POSIX
// byte-range locks, which the server arbitrates between clients (docs/database.md).

#include <string>

namespace maskfarm {

class JobLock {
 public:
  // Takes the lock for `what` (e.g. "annotate") or throws std::runtime_error naming the database
  // and the job that holds it (host, pid, since when, what).
  JobLock(const std::string& database, const std::string& what);
  ~JobLock();
  JobLock(const JobLock&) = delete;
  JobLock& operator=(const JobLock&) = delete;

  static std::string LockPath(const std::string& database) { return database + ".lock"; }

 private:
  int fd_ = -1;
};

}  // namespace maskfarm
