#include "slam_runner/server_backend.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "maskfarm ";

// Writes all of `text`; false when the server's stdin is closed (it died).
bool WriteAll(int fd, const std::string& text) {
  for (size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

long FileSize(const std::string& path) {
  std::error_code error;
  const auto size = fs::file_size(path, error);
  return error ? 0 : static_cast<long>(size);
}

}  // namespace

ServerBackend::ServerBackend(CommandBackendOptions options) : options_(std::move(options)) {
  // A server that died leaves its stdin pipe without a reader: writing to it must be an error to
  // handle, not a signal that ends the worker.
  ::signal(SIGPIPE, SIG_IGN);
  log_ = (fs::absolute(options_.work_dir) / ("server-" + std::to_string(::getpid()) + ".log")).string();
}

ServerBackend::~ServerBackend() {
  if (server_.pid < 0) return;
  ::close(server_.to_child);  // end of the runs: a server reads EOF and exits
  server_.to_child = -1;
  WaitGuarded(server_, std::chrono::steady_clock::now() + std::chrono::seconds(2));
}

ServerBackend::Deadline ServerBackend::Timeout() const {
  return std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                std::chrono::duration<double>(options_.timeout_seconds));
}

// The last 2,000 bytes the server wrote to its stderr after `offset`.
std::string ServerBackend::LogSince(long offset) const {
  std::ifstream in(log_, std::ios::binary);
  in.seekg(std::max(offset, FileSize(log_) - 2000));
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The next protocol line: `expected` (ready, done), failed (its reason in `detail`), the server's end, the deadline,
// or a "maskfarm ..." line that means nothing (in `detail`).
ServerBackend::Reply ServerBackend::Await(const std::string& expected, Deadline deadline, std::string& detail) {
  for (;;) {
    for (size_t end; (end = buffer_.find('\n')) != std::string::npos;) {
      const std::string line = buffer_.substr(0, end);
      buffer_.erase(0, end + 1);
      if (line.rfind(kPrefix, 0) != 0) continue;  // the program's own chatter
      const std::string word = line.substr(std::string(kPrefix).size());
      if (word == expected) return Reply::kDone;
      if (word.rfind("failed", 0) == 0) {
        detail = word.size() > 7 ? word.substr(7) : "(no reason given)";
        return Reply::kFailed;
      }
      detail = line.substr(0, 200);
      return Reply::kGarbage;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return Reply::kTimeout;
    pollfd in{server_.from_child, POLLIN, 0};
    const int ready = ::poll(&in, 1, static_cast<int>(std::min<long>(left.count(), 1000)));
    if (ready < 0 && errno != EINTR) return Reply::kEnded;
    if (ready <= 0) continue;
    char chunk[4096];
    const ssize_t n = ::read(server_.from_child, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Reply::kEnded;
    buffer_.append(chunk, static_cast<size_t>(n));
  }
}

// After a run that did not end with "done" (and before a restart): the server is gone or killed;
// the run's status says how.
void ServerBackend::Stop(RunResult& result, Reply reply) {
  if (reply == Reply::kEnded) {
    // It closed its stdout: it is ending, or will not answer again.
    const int status = WaitGuarded(server_, std::chrono::steady_clock::now() + std::chrono::seconds(5));
    result.status = status == -1 ? RunStatus::kTimeout : RunStatus::kCrashed;
    result.exit_code = status == -1              ? 128 + SIGKILL
                       : WIFEXITED(status)       ? WEXITSTATUS(status)
                       : WIFSIGNALED(status)     ? 128 + WTERMSIG(status)
                                                 : -1;
    result.log_tail = "the SLAM server ended (exit " + std::to_string(result.exit_code) + ")\n";
  } else {
    KillGuarded(server_);
    result.status = reply == Reply::kTimeout ? RunStatus::kTimeout : RunStatus::kFailed;
    result.exit_code = 128 + SIGKILL;
  }
  buffer_.clear();
}

bool ServerBackend::Start(RunResult& result) {
  if (server_.pid > 0) return true;
  fs::create_directories(options_.work_dir);
  server_ = StartGuarded({options_.command, {{"workdir", fs::absolute(options_.work_dir).string()}}, log_, ""});
  ++starts_;
  if (server_.pid < 0) {
    result.status = RunStatus::kError;
    result.exit_code = -1;
    result.log_tail = "cannot start a process for the SLAM server\n";
    return false;
  }
  std::string detail;
  const Reply reply = Await("ready", Timeout(), detail);
  if (reply == Reply::kDone) return true;
  Stop(result, reply);
  result.log_tail = (reply == Reply::kTimeout ? "the SLAM server was not ready within the run timeout\n"
                     : reply == Reply::kEnded ? result.log_tail
                                              : "the SLAM server did not start: " + detail + "\n") +
                    LogSince(0);
  // The shell's "not found" / "not executable": nothing ran, which is no score of the SLAM.
  if (reply == Reply::kEnded && (result.exit_code == 126 || result.exit_code == 127)) result.status = RunStatus::kError;
  return false;
}

RunResult ServerBackend::Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) {
  ExternalRun run = StartExternalRun(sequence, mask, options_, runs_++);
  RunResult& result = run.result;
  const SequenceView& view = run.view;
  const std::string& output = run.output;
  for (const std::string& field : {view.directory, view.list, output}) {
    if (field.find_first_of("\t\n") != std::string::npos) {
      throw std::runtime_error(field + ": a path with a tab or a newline cannot be sent to a SLAM server");
    }
  }
  if (Start(result)) {
    const long log_offset = FileSize(log_);
    std::string detail;
    Reply reply = Reply::kEnded;
    if (WriteAll(server_.to_child, std::string(kPrefix) + "run\t" + std::to_string(seed) + "\t" +
                                       view.directory + "\t" + view.list + "\t" + output + "\n")) {
      reply = Await("done", Timeout(), detail);
    }
    if (reply == Reply::kDone) {
      CollectTrajectory(sequence, output, options_.trajectory_format, view.clock, result);
    } else if (reply == Reply::kFailed) {
      result.status = RunStatus::kFailed;
      result.log_tail = "the SLAM server failed the run: " + detail + "\n";
    } else {
      Stop(result, reply);
      if (reply == Reply::kGarbage) result.log_tail = "the SLAM server answered '" + detail + "'\n";
      if (reply == Reply::kTimeout) result.log_tail = "the SLAM server gave no answer within the run timeout\n";
    }
    if (result.status != RunStatus::kOk) result.log_tail += LogSince(log_offset);
  }
  return EndExternalRun(run);
}

}  // namespace maskfarm
