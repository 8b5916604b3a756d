#include "annotator/worker_pool.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace maskfarm {

namespace {

constexpr size_t kStderrTail = 2000;

void WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("worker pipe closed");
    done += static_cast<size_t>(n);
  }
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
  int in[2], out[2], err[2];
  if (::pipe2(in, O_CLOEXEC) || ::pipe2(out, O_CLOEXEC) || ::pipe2(err, O_CLOEXEC)) {
    throw std::runtime_error(std::string("cannot create worker pipes: ") + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot start a worker: ") + std::strerror(errno));
  if (pid == 0) {
    // Workers die with the coordinator, even when it is SIGKILLed.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    ::dup2(in[0], 0);
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    std::vector<char*> args;
    for (auto& a : argv_) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  ::close(err[1]);
  w.pid = pid;
  w.to_child = in[1];
  w.from_child = out[0];
  w.errors = err[0];
  ::fcntl(w.errors, F_SETFL, O_NONBLOCK);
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
  for (Worker& w : workers_) {
    if (queue_.empty()) return;
    if (w.task) continue;
    w.task = std::move(queue_.front());
    queue_.pop_front();
    w.started = std::chrono::steady_clock::now();
    try {
      WriteAll(w.to_child, w.task->line + "\n");
    } catch (const std::runtime_error&) {
      // The worker died between tasks; Next() reaps it and reports this task.
    }
  }
}

std::optional<WorkerOutcome> WorkerPool::Reap(Worker& w, bool timed_out) {
  WorkerOutcome outcome;
  outcome.id = w.task ? w.task->id : 0;
  outcome.timed_out = timed_out;
  if (timed_out) ::kill(w.pid, SIGKILL);
  // Drain what the worker said before it went.
  char buffer[4096];
  ssize_t n;
  while ((n = ::read(w.errors, buffer, sizeof buffer)) > 0) w.stderr_tail.append(buffer, static_cast<size_t>(n));
  ::close(w.to_child);
  ::close(w.from_child);
  ::close(w.errors);
  int status = 0;
  ::waitpid(w.pid, &status, 0);
  outcome.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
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
      char buffer[65536];
      if (fds[2 * i + 1].revents & POLLIN) {
        const ssize_t n = ::read(w.errors, buffer, sizeof buffer);
        if (n > 0) {
          w.stderr_tail.append(buffer, static_cast<size_t>(n));
          if (w.stderr_tail.size() > 4 * kStderrTail) {
            w.stderr_tail.erase(0, w.stderr_tail.size() - kStderrTail);
          }
        }
      }
      if (fds[2 * i].revents & (POLLIN | POLLHUP | POLLERR)) {
        const ssize_t n = ::read(w.from_child, buffer, sizeof buffer);
        if (n <= 0) {
          if (auto outcome = Reap(w, false)) return outcome;
          continue;
        }
        w.reply_buffer.append(buffer, static_cast<size_t>(n));
        const size_t newline = w.reply_buffer.find('\n');
        if (newline != std::string::npos && w.task) {
          WorkerOutcome outcome;
          outcome.id = w.task->id;
          outcome.answered = true;
          outcome.reply = w.reply_buffer.substr(0, newline);
          w.reply_buffer.erase(0, newline + 1);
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
