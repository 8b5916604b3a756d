#include "annotator/progress.h"

#include <unistd.h>

#include <cstdio>

namespace maskfarm {

Progress::Progress(std::string what, long total, bool enabled)
    : what_(std::move(what)),
      total_(total),
      enabled_(enabled),
      terminal_(::isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void Progress::Update(long done) {
  done_ = done;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since >= (terminal_ ? 0.5 : 5.0)) {
    last_print_ = now;
    Print(false);
  }
}

void Progress::Finish() {
  if (enabled_ && total_ > 0) Print(true);
  enabled_ = false;
}

void Progress::Print(bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
  std::fprintf(stderr, "%s%s: %ld/%ld (%.0f%%), %.1f/s, %s %.0f s%s", terminal_ ? "\r" : "",
               what_.c_str(), done_, total_, total_ ? 100.0 * done_ / total_ : 100.0, rate,
               final ? "took" : "ETA", final ? elapsed : eta,
               terminal_ && !final ? "   " : "\n");
  std::fflush(stderr);
}

}  // namespace maskfarm
