#include "db/job_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>

namespace maskfarm {

namespace {

// "host H, pid P, since T, what" of the holder, as it wrote it; empty if it had not yet.
std::string HolderOf(int fd) {
  char text[512];
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  if (n <= 0) return "";
  std::string holder(text, static_cast<size_t>(n));
  while (!holder.empty() && (holder.back() == '\n' || holder.back() == '\0')) holder.pop_back();
  return holder;
}

std::string Describe(const std::string& what) {
  char host[256] = "?";
  ::gethostname(host, sizeof host - 1);
  char since[32] = "?";
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  if (::gmtime_r(&now, &utc)) std::strftime(since, sizeof since, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return "host " + std::string(host) + ", pid " + std::to_string(::getpid()) + ", since " + since + ", " + what +
         "\n";
}

}  // namespace

JobLock::JobLock(const std::string& database, const std::string& what) {
  if (std::filesystem::is_directory(database)) throw std::runtime_error(database + ": is a folder, not a database file");
  const std::string path = LockPath(database);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the job lock: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    const std::string holder = HolderOf(fd_);
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK) throw std::runtime_error(path + ": cannot take the job lock: " + std::strerror(error));
    throw std::runtime_error(database + ": another maskfarm job is using this database (" +
                             (holder.empty() ? std::string("it is just starting") : holder) +
                             "); wait for it to end, or stop it");
  }
  const std::string holder = Describe(what);
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, holder.data(), holder.size(), 0) < 0) {
    // Nothing to do: the lock is the flock; the text only names the holder to a refused job.
  }
}

JobLock::~JobLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace maskfarm
