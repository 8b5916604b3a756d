#include "annotator/worker_pool.h"

#include "annotator/frame_protocol.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace maskfarm {

namespace {

constexpr size_t kStderrTail = 2000;

void Pipe(int fds[2]) {
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("cannot create worker pipes: ") + std::strerror(errno));
  }
}

// In the child: puts `fd` at `target` (both may be any numbers, including each other's).
void MoveTo(int fd, int target) {
  if (fd != target) ::dup2(fd, target);
  ::fcntl(target, F_SETFD, 0);
}

[[noreturn]] void ExecWorker(const std::vector<std::string>& argv, pid_t parent, int tasks,
                             int replies, int log) {
  // Workers die with the coordinator, even when it is SIGKILLed.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(1);
  // Out of the way of 0-4 first, so no dup2 below overwrites a descriptor still needed.
  tasks = ::fcntl(tasks, F_DUPFD_CLOEXEC, 10);
  replies = ::fcntl(replies, F_DUPFD_CLOEXEC, 10);
  log = ::fcntl(log, F_DUPFD_CLOEXEC, 10);
  const int null = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  MoveTo(null, 0);
  MoveTo(log, 1);
  MoveTo(log, 2);
  MoveTo(tasks, kTaskFd);
  MoveTo(replies, kReplyFd);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  ::execv(args[0], args.data());
  ::_exit(127);
}

}  // namespace

WorkerPool::WorkerPool(std::vector<std::string> argv, int workers) : argv_(std::move(argv)) {
  ::signal(SIGPIPE, SIG_IGN);  // a dead worker must not kill the coordinator
  workers_.resize(static_cast<size_t>(std::max(1, workers)));
  for (Worker& w : workers_) Start(w);
}

WorkerPool::~WorkerPool() {
  for (Worker& w : workers_) Stop(w, true);
}

void WorkerPool::Start(Worker& w) {
  int tasks[2], replies[2], log[2];
  Pipe(tasks);
  Pipe(replies);
  Pipe(log);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot start a worker: ") + std::strerror(errno));
  if (pid == 0) ExecWorker(argv_, parent, tasks[0], replies[1], log[1]);
  ::close(tasks[0]);
  ::close(replies[1]);
  ::close(log[1]);
  w.pid = pid;
  w.to_child = tasks[1];
  w.from_child = replies[0];
  w.errors = log[0];
  // Never block on a worker: a large task waits in the outbox while the others are served.
  ::fcntl(w.to_child, F_SETFL, O_NONBLOCK);
  ::fcntl(w.errors, F_SETFL, O_NONBLOCK);
  w.outbox.clear();
  w.reply_buffer.clear();
  w.stderr_tail.clear();
  w.task.reset();
}

void WorkerPool::Stop(Worker& w, bool kill) {
  if (w.pid < 0) return;
  if (kill) ::kill(w.pid, SIGKILL);
  ::close(w.to_child);
  ::close(w.from_child);
  ::close(w.errors);
  int status = 0;
  ::waitpid(w.pid, &status, 0);
  w.pid = -1;
}

void WorkerPool::Submit(WorkerTask task) {
  queue_.push_back(std::move(task));
  Dispatch();
}

size_t WorkerPool::Pending() const {
  size_t n = queue_.size();
  for (const Worker& w : workers_) n += w.task ? 1 : 0;
  return n;
}

void WorkerPool::Dispatch() {
  for (size_t i = 0; i < workers_.size(); ++i) {
    Worker& w = workers_[i];
    if (queue_.empty()) return;
    if (w.task) continue;
    auto task = std::find_if(queue_.begin(), queue_.end(), [&](const WorkerTask& t) {
      return t.worker < 0 || static_cast<size_t>(t.worker) == i;
    });
    if (task == queue_.end()) task = std::prev(queue_.end());
    w.task = std::move(*task);
    queue_.erase(task);
    w.started = std::chrono::steady_clock::now();
    w.outbox = Frame(w.task->payload);
    Flush(w);
  }
}

void WorkerPool::Flush(Worker& w) {
  while (!w.outbox.empty()) {
    const ssize_t n = ::write(w.to_child, w.outbox.data(), w.outbox.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) return;  // the pipe is full: poll says when to go on
    if (n <= 0) {
      w.outbox.clear();  // the worker died; Next() reaps it and reports its task
      return;
    }
    w.outbox.erase(0, static_cast<size_t>(n));
  }
}

void WorkerPool::ReadLog(Worker& w) {
  char buffer[65536];
  ssize_t n;
  while ((n = ::read(w.errors, buffer, sizeof buffer)) > 0) {
    w.stderr_tail.append(buffer, static_cast<size_t>(n));
    if (w.stderr_tail.size() > 4 * kStderrTail) w.stderr_tail.erase(0, w.stderr_tail.size() - kStderrTail);
  }
}

std::optional<WorkerOutcome> WorkerPool::Reap(Worker& w, bool timed_out) {
  WorkerOutcome outcome;
  outcome.id = w.task ? w.task->id : 0;
  outcome.timed_out = timed_out;
  ::kill(w.pid, SIGKILL);  // it may be alive still: timed out, or it broke the protocol
  int status = 0;
  ::waitpid(w.pid, &status, 0);
  ReadLog(w);  // what it said before it went
  ::close(w.to_child);
  ::close(w.from_child);
  ::close(w.errors);
  outcome.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (timed_out) outcome.exit_status = 128 + SIGKILL;
  if (w.stderr_tail.size() > kStderrTail) w.stderr_tail = w.stderr_tail.substr(w.stderr_tail.size() - kStderrTail);
  outcome.stderr_tail = w.stderr_tail;
  const bool had_task = w.task.has_value();
  w.pid = -1;
  Start(w);
  Dispatch();
  if (!had_task) return std::nullopt;
  return outcome;
}

std::optional<WorkerOutcome> WorkerPool::Next() {
  for (;;) {
    Dispatch();
    if (Pending() == 0) return std::nullopt;
    std::vector<pollfd> fds;
    for (Worker& w : workers_) {
      fds.push_back({w.from_child, POLLIN, 0});
      fds.push_back({w.errors, POLLIN, 0});
      fds.push_back({w.to_child, static_cast<short>(w.outbox.empty() ? 0 : POLLOUT), 0});
    }
    // Wake up at the earliest deadline of a running task.
    double wait = 1.0;
    const auto now = std::chrono::steady_clock::now();
    for (Worker& w : workers_) {
      if (!w.task) continue;
      const double left = w.task->timeout_seconds - std::chrono::duration<double>(now - w.started).count();
      wait = std::min(wait, std::max(0.0, left));
    }
    const int ready = ::poll(fds.data(), fds.size(), static_cast<int>(wait * 1000) + 1);
    if (ready < 0 && errno != EINTR) throw std::runtime_error("poll on workers failed");
    for (size_t i = 0; i < workers_.size(); ++i) {
      Worker& w = workers_[i];
      if (fds[3 * i + 2].revents & (POLLOUT | POLLERR | POLLHUP)) Flush(w);
      if (fds[3 * i + 1].revents & POLLIN) ReadLog(w);
      if (fds[3 * i].revents & (POLLIN | POLLHUP | POLLERR)) {
        char buffer[65536];
        const ssize_t n = ::read(w.from_child, buffer, sizeof buffer);
        if (n <= 0) {
          if (auto outcome = Reap(w, false)) return outcome;
          continue;
        }
        w.reply_buffer.append(buffer, static_cast<size_t>(n));
        std::string reply;
        bool whole = false;
        try {
          whole = TakeFrame(w.reply_buffer, reply);
        } catch (const std::runtime_error& e) {
          w.stderr_tail += std::string("\nmaskfarm: the worker broke the protocol: ") + e.what() + "\n";
          if (auto outcome = Reap(w, false)) return outcome;
          continue;
        }
        if (whole && w.task) {
          WorkerOutcome outcome;
          outcome.id = w.task->id;
          outcome.answered = true;
          outcome.reply = std::move(reply);
          w.task.reset();
          w.stderr_tail.clear();
          Dispatch();
          return outcome;
        }
      }
      if (w.task && std::chrono::duration<double>(std::chrono::steady_clock::now() - w.started).count() >
                        w.task->timeout_seconds) {
        if (auto outcome = Reap(w, true)) return outcome;
      }
    }
  }
}

}  // namespace maskfarm
