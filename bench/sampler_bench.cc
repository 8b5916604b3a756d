// Sampler benchmark (issue: 200 masks, l = 20,000, k0 = k1 = 25, p = 7; and 200 masks,
// l = 100,000, p = 1; targets under 1 s and under 256 MB peak each, one core).
// Each case runs in its own child process so that its peak resident memory is its own.
#include "sampler/mask_sampler.h"

#include <tbb/global_control.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>

namespace {

void RunCase(int length, int classes, int count) {
  tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
  const auto start = std::chrono::steady_clock::now();
  maskfarm::SamplerOptions options;
  options.space = {length, 25, 25};
  options.classes = classes;
  options.seed = 1;
  const maskfarm::MaskSampler sampler(options);
  const auto tables = std::chrono::steady_clock::now();
  size_t masked = 0;
  for (int i = 0; i < count; ++i) {
    const maskfarm::TemporalMask mask = sampler.Sample("bench", static_cast<uint64_t>(i));
    for (uint8_t b : mask.bits) masked += b;
  }
  const auto end = std::chrono::steady_clock::now();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double total = std::chrono::duration<double>(end - start).count();
  std::printf("l=%-6d p=%d q=%d k0=k1=25: total %.3f s (tables %.3f s, sampling %.3f s), "
              "peak RSS %.1f MB, |E| has %u bits, masked fraction %.3f -> %s\n",
              length, classes, count, total,
              std::chrono::duration<double>(tables - start).count(),
              std::chrono::duration<double>(end - tables).count(), usage.ru_maxrss / 1024.0,
              boost::multiprecision::msb(sampler.Space().Count()) + 1,
              static_cast<double>(masked) / (static_cast<double>(length) * classes * count),
              total < 1.0 && usage.ru_maxrss < 256 * 1024 ? "within target" : "MISSES target");
}

}  // namespace

int main() {
  const int cases[][3] = {{20000, 7, 200}, {100000, 1, 200}};
  for (const auto& c : cases) {
    std::fflush(stdout);
    const pid_t child = fork();
    if (child == 0) {
      RunCase(c[0], c[1], c[2]);
      std::fflush(stdout);
      _exit(0);
    }
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return 1;
  }
  return 0;
}
