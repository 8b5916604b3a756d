#include "annotator/interrupt_notice.h"

#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace maskfarm {

namespace {

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
// Written before the handlers are installed; the handler only reads them (async-signal-safe).
char notice_head[512];
char notice_tail[1024];

void Notify(int signal) {
  char number[4] = {static_cast<char>('0' + signal / 10 % 10), static_cast<char>('0' + signal % 10), 0, 0};
  const char* digits = signal < 10 ? number + 1 : number;
  for (const char* part : {static_cast<const char*>(notice_head), digits, static_cast<const char*>(notice_tail)}) {
    if (::write(STDERR_FILENO, part, std::strlen(part)) < 0) break;
  }
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

}  // namespace

InterruptNotice::InterruptNotice(const std::string& what, const std::string& advice) {
  std::snprintf(notice_head, sizeof notice_head, "%s: interrupted by signal ", what.c_str());
  std::snprintf(notice_tail, sizeof notice_tail, "; %s\n", advice.c_str());
  for (int s : kSignals) ::signal(s, Notify);
}

InterruptNotice::~InterruptNotice() {
  for (int s : kSignals) ::signal(s, SIG_DFL);
}

}  // namespace maskfarm
