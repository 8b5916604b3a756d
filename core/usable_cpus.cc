#include "core/usable_cpus.h"

#include <sched.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

namespace maskfarm {

namespace {

std::string ReadSmallFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// CPUs a quota of `quota` per `period` microseconds allows, or 0 for no quota.
int QuotaCpus(double quota, double period) {
  if (!(quota > 0) || !(period > 0)) return 0;
  return std::max(1, static_cast<int>(std::ceil(quota / period - 1e-9)));
}

// This process's cgroup v2 folder (the "0::/path" line of /proc/self/cgroup).
std::string CgroupV2Folder() {
  std::ifstream in("/proc/self/cgroup");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("0::", 0) == 0) return "/sys/fs/cgroup" + line.substr(3);
  }
  return "/sys/fs/cgroup";
}

}  // namespace

int UsableCpus(int affinity, const std::string& cpu_max, const std::string& cfs_quota,
               const std::string& cfs_period) {
  int cpus = std::max(1, affinity);
  std::istringstream v2(cpu_max);
  std::string quota;
  double period = 0;
  if (v2 >> quota >> period && quota != "max") {
    if (const int q = QuotaCpus(std::atof(quota.c_str()), period)) cpus = std::min(cpus, q);
  }
  if (!cfs_quota.empty() && !cfs_period.empty()) {  // v1: a quota of -1 means none
    if (const int q = QuotaCpus(std::atof(cfs_quota.c_str()), std::atof(cfs_period.c_str()))) {
      cpus = std::min(cpus, q);
    }
  }
  return cpus;
}

int UsableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  int affinity = ::sched_getaffinity(0, sizeof set, &set) == 0
                     ? CPU_COUNT(&set)
                     : static_cast<int>(std::thread::hardware_concurrency());
  return UsableCpus(affinity, ReadSmallFile(CgroupV2Folder() + "/cpu.max"),
                    ReadSmallFile("/sys/fs/cgroup/cpu/cpu.cfs_quota_us"),
                    ReadSmallFile("/sys/fs/cgroup/cpu/cpu.cfs_period_us"));
}

}  // namespace maskfarm
