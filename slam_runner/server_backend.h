#pragma once
// An external SLAM kept running: started once per worker, it is handed one run after another on
// a line protocol (docs/farm.md, "The server protocol"), so that a SLAM that can reset between
// runs loads its vocabulary and starts its threads once, not once per run.
//
// maskfarm writes to the program's stdin, one line per run, fields separated by tabs:
//   maskfarm run<TAB><seed><TAB><view folder><TAB><frame list><TAB><trajectory to write>
// and reads its stdout for lines that start with "maskfarm ":
//   maskfarm ready            once, when it is ready for the first run
//   maskfarm done             the trajectory of the run is written
//   maskfarm failed <why>     the run could not be done (scored as a failed run)
// Every other stdout line is the program's own chatter and is ignored. At the end of the job its
// stdin closes. A server that dies, hangs (no answer within the run timeout) or answers garbage
// costs that run (crashed, timeout, failed, as with the command backend) and is started again
// for the next one.

#include "slam_runner/command_backend.h"
#include "slam_runner/guarded_process.h"

#include <chrono>
#include <string>

namespace maskfarm {

class ServerBackend : public SlamBackend {
 public:
  // The options of the command backend: `command` starts the server (no placeholders but
  // {workdir}), the rest as there.
  explicit ServerBackend(CommandBackendOptions options);
  ~ServerBackend() override;
  std::string Name() const override { return "server"; }
  RunResult Run(const Sequence& sequence, const TemporalMask& mask, uint64_t seed) override;

  int Starts() const { return starts_; }  // how many times the server was started

 private:
  enum class Reply { kDone, kFailed, kEnded, kTimeout, kGarbage };
  using Deadline = std::chrono::steady_clock::time_point;

  bool Start(RunResult& result);
  Reply Await(const std::string& expected, Deadline deadline, std::string& detail);
  void Stop(RunResult& result, Reply reply);
  std::string LogSince(long offset) const;
  Deadline Timeout() const;

  CommandBackendOptions options_;
  GuardedProcess server_;
  std::string buffer_;  // what was read from its stdout past the last full line
  std::string log_;     // its stderr
  int runs_ = 0, starts_ = 0;
};

}  // namespace maskfarm
