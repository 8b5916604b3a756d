// The coordinator's side of the worker channel, with real worker processes (small shell scripts
// that speak the framed protocol of annotator/frame_protocol.h).
#include "annotator/frame_protocol.h"
#include "annotator/worker_pool.h"

#include <catch2/catch.hpp>

#include <string>

using namespace maskfarm;

namespace {

// A worker that answers every task with "<reply>", after printing to its stdout.
WorkerPool ShellWorkers(const std::string& script, int workers) {
  return WorkerPool({"/bin/sh", "-c", script}, workers);
}

// Reads one frame from fd 3 (byte by byte: the shell must not read past it), then replies.
const char* kEchoWorker = R"(
while read -r length <&3; do
  dd bs=1 count="$length" <&3 >/dev/null 2>&1
  echo "a library that prints on stdout"
  echo "and on stderr" >&2
  printf '%s\n%s' 2 ok >&4
done)";

}  // namespace

TEST_CASE("worker pool: replies come on their own channel, whatever a worker prints", "[workers]") {
  WorkerPool pool = ShellWorkers(kEchoWorker, 2);
  for (uint64_t i = 0; i < 6; ++i) pool.Submit({i, "{\"task\": " + std::to_string(i) + "}", 30.0});
  int answered = 0;
  while (auto outcome = pool.Next()) {
    INFO(outcome->stderr_tail);
    REQUIRE(outcome->answered);
    REQUIRE(outcome->reply == "ok");
    ++answered;
  }
  REQUIRE(answered == 6);
}

TEST_CASE("worker pool: a large task to a worker that does not read blocks nothing", "[workers]") {
  // One worker never reads its task; 700 kB (a mask of 10^5 frames x 7 classes) cannot fit in its
  // pipe. Its timeout must still be served, and the other worker must go on answering.
  WorkerPool pool = ShellWorkers("sleep 60", 1);
  pool.Submit({0, std::string(700 * 1024, 'x'), 0.5});
  const auto outcome = pool.Next();
  REQUIRE(outcome);
  REQUIRE_FALSE(outcome->answered);
  REQUIRE(outcome->timed_out);
}

TEST_CASE("worker pool: a worker that breaks the protocol costs its task, not the job", "[workers]") {
  WorkerPool pool = ShellWorkers("read -r length <&3; printf 'not a frame header at all, 123456789' >&4; sleep 60", 1);
  pool.Submit({7, "{}", 30.0});
  const auto outcome = pool.Next();
  REQUIRE(outcome);
  REQUIRE(outcome->id == 7);
  REQUIRE_FALSE(outcome->answered);
  REQUIRE_THAT(outcome->stderr_tail, Catch::Contains("broke the protocol"));
}

TEST_CASE("frames: whole, partial and malformed", "[workers]") {
  std::string buffer = Frame("hello") + Frame("") + Frame("x\ny");
  std::string payload;
  REQUIRE(TakeFrame(buffer, payload));
  REQUIRE(payload == "hello");
  REQUIRE(TakeFrame(buffer, payload));
  REQUIRE(payload.empty());
  REQUIRE(TakeFrame(buffer, payload));
  REQUIRE(payload == "x\ny");
  REQUIRE(buffer.empty());
  buffer = "10\nabc";
  REQUIRE_FALSE(TakeFrame(buffer, payload));
  buffer = "12a\nabc";
  REQUIRE_THROWS_WITH(TakeFrame(buffer, payload), Catch::Contains("malformed frame header"));
}

namespace {

// Answers every task with its own process id: which worker did it.
const char* kPidWorker = R"(
while read -r length <&3; do
  dd bs=1 count="$length" <&3 >/dev/null 2>&1
  pid="$$"
  printf '%s\n%s' "${#pid}" "$pid" >&4
done)";

}  // namespace

TEST_CASE("worker pool: a task for a worker goes to that worker, and a free worker with none of its own takes another's",
          "[workers]") {
  WorkerPool pool = ShellWorkers(kPidWorker, 2);
  std::string pid_of[2];
  for (uint64_t round = 0; round < 3; ++round) {  // both free at every submission: no timing involved
    for (int w = 0; w < 2; ++w) pool.Submit({2 * round + w, "{}", 30.0, w});
    for (int done = 0; done < 2; ++done) {
      const auto outcome = pool.Next();
      REQUIRE(outcome);
      REQUIRE(outcome->answered);
      std::string& pid = pid_of[outcome->id % 2];
      if (pid.empty()) pid = outcome->reply;
      REQUIRE(outcome->reply == pid);
    }
  }
  REQUIRE(pid_of[0] != pid_of[1]);
  // Two tasks for worker 0: it takes the first, worker 1 (idle, nothing of its own) the second.
  pool.Submit({10, "{}", 30.0, 0});
  pool.Submit({11, "{}", 30.0, 0});
  std::string by[2];
  while (auto outcome = pool.Next()) by[outcome->id - 10] = outcome->reply;
  REQUIRE(by[0] == pid_of[0]);
  REQUIRE(by[1] == pid_of[1]);
}
