#pragma once
// A job stopped by Ctrl-C, a kill or a closed terminal says so, and how to go on, before it ends:
// a line on stderr from the signal handler, then the signal's default action (so the exit status
// still says which signal ended it). Everything recorded until then stays.

#include <string>

namespace maskfarm {

class InterruptNotice {
 public:
  // While it lives: SIGINT, SIGTERM and SIGHUP print "<what>: interrupted by signal N; <advice>".
  InterruptNotice(const std::string& what, const std::string& advice);
  ~InterruptNotice();
  InterruptNotice(const InterruptNotice&) = delete;
  InterruptNotice& operator=(const InterruptNotice&) = delete;
};

}  // namespace maskfarm
