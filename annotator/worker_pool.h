#pragma once
// Worker processes for SLAM runs. Each worker is this executable started as `maskfarm worker`,
// reading task frames on its fd 3 and answering one reply frame per task on its fd 4
// (annotator/frame_protocol.h); its stdout and stderr are its log. A worker that
// crashes (signal, abort), hangs past its task's timeout, or exits is replaced; its task comes
// back as a failed outcome with the exit status and the tail of its stderr. The coordinator is the
// only process that writes the database.

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

struct WorkerTask {
  uint64_t id = 0;
  std::string payload;     // the task message (JSON)
  double timeout_seconds = 600.0;
  // The worker (0 .. workers-1) that should do it, or -1 for any: a worker keeps what its runs
  // left behind (orbvo's shared prefixes), so runs that share work go to one worker. A free worker
  // with nothing of its own queued takes the newest task of another, not to idle.
  int worker = -1;
};

struct WorkerOutcome {
  uint64_t id = 0;
  bool answered = false;   // the worker replied: `reply` holds its message
  std::string reply;
  bool timed_out = false;  // killed after timeout_seconds
  int exit_status = 0;     // when not answered: the exit code, or 128 + signal
  std::string stderr_tail;
};

class WorkerPool {
 public:
  // `argv` starts a worker (argv[0] is the executable).
  WorkerPool(std::vector<std::string> argv, int workers);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void Submit(WorkerTask task);
  // Blocks until a task finishes; nullopt when nothing is queued or running.
  std::optional<WorkerOutcome> Next();
  size_t Pending() const;

 private:
  struct Worker {
    int pid = -1;
    int to_child = -1, from_child = -1, errors = -1;  // tasks (non-blocking), replies, log
    std::string outbox;                               // task bytes not yet written
    std::string reply_buffer, stderr_tail;
    std::optional<WorkerTask> task;
    std::chrono::steady_clock::time_point started;
  };

  void Start(Worker& w);
  void Stop(Worker& w, bool kill);
  void Dispatch();
  void Flush(Worker& w);
  void ReadLog(Worker& w);
  std::optional<WorkerOutcome> Reap(Worker& w, bool timed_out);

  std::vector<std::string> argv_;
  std::vector<Worker> workers_;
  std::deque<WorkerTask> queue_;
};

}  // namespace maskfarm
