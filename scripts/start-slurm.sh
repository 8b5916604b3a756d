#!/usr/bin/env bash
# Starts a single-node Slurm cluster on this machine (munge, slurmctld, slurmd; 2 CPUs, partition
# "debug"), for the tests of `maskfarm slurm`. Needs root and Debian's slurm-wlm and munge
# (scripts/install-deps.sh). Idempotent: a cluster that answers is left as it is.
# Prints nothing on success; exits non-zero with one line saying why otherwise.
set -euo pipefail
up() { sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; }
if up; then exit 0; fi
[ "$(id -u)" = 0 ] || { echo "start-slurm: needs root (slurmd runs jobs as any user)" >&2; exit 1; }
for program in munged slurmctld slurmd sbatch; do
  command -v "$program" >/dev/null || { echo "start-slurm: $program not installed (scripts/install-deps.sh)" >&2; exit 1; }
done
host=$(hostname -s)
cpus=$(nproc)
state=/var/lib/maskfarm-slurm
mkdir -p "$state/ctld" "$state/d" /etc/slurm /run/munge /var/log/slurm
if [ ! -s /etc/munge/munge.key ]; then
  mkdir -p /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
chmod 0700 /etc/munge; chmod 0400 /etc/munge/munge.key
pgrep -x munged >/dev/null || runuser -u munge -- /usr/sbin/munged
cat > /etc/slurm/slurm.conf <<CONF
# Written by maskfarm's scripts/start-slurm.sh: a one-node test cluster.
ClusterName=maskfarm-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
rm -f /etc/slurm/cgroup.conf  # no cgroup plugins: proctrack/linuxproc, task/none
pgrep -x slurmctld >/dev/null || /usr/sbin/slurmctld
pgrep -x slurmd >/dev/null || /usr/sbin/slurmd
for _ in $(seq 1 60); do
  if up; then exit 0; fi
  scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true
  sleep 1
done
echo "start-slurm: the cluster did not come up; see /var/log/slurm/slurmctld.log and slurmd.log" >&2
exit 1
