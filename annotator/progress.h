#pragma once
// Progress of long work on stderr: done/total, rate and ETA; one updating line on a terminal, a
// line every few seconds otherwise.

#include <chrono>
#include <string>

namespace maskfarm {

class Progress {
 public:
  Progress(std::string what, long total, bool enabled = true);
  void Update(long done);
  void Finish();

 private:
  void Print(bool final);

  std::string what_;
  long total_, done_ = 0;
  bool enabled_, terminal_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace maskfarm
