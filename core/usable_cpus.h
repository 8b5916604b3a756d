#pragma once
// How many CPUs this process may use: what `--jobs 0` means. On a cluster a task is given a few
// CPUs of a large node (by affinity or by a cgroup quota), and starting a worker per core of the
// node would oversubscribe them.

#include <string>

namespace maskfarm {

// The smaller of the CPUs in this process's affinity mask (sched_getaffinity) and the cgroup CPU
// quota (cgroup v2 cpu.max, or v1 cpu.cfs_quota_us / cpu.cfs_period_us), rounded up; at least 1.
int UsableCpus();

// The same, from the given affinity count and cgroup file contents (empty when absent), for tests.
// `cpu_max` is cgroup v2's "QUOTA PERIOD" or "max PERIOD"; `cfs_quota` and `cfs_period` are v1's.
int UsableCpus(int affinity, const std::string& cpu_max, const std::string& cfs_quota,
               const std::string& cfs_period);

}  // namespace maskfarm
