#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for testing batches on a real scheduler
# (Debian's slurm-wlm + munge): `start` writes DIR/slurm.conf (this host, all its cores
# and 90 % of its memory in one partition), starts munged, slurmctld and slurmd and
# waits until the node is idle; `stop` stops them. Run as root. Use the cluster with
# SLURM_CONF=DIR/slurm.conf (printed by start).
#
#   scripts/slurm_local.sh start [DIR]    # default /tmp/inspectmap_slurm
#   scripts/slurm_local.sh stop [DIR]
set -euo pipefail
mode="${1:?start or stop}"
dir="${2:-/tmp/inspectmap_slurm}"
host="$(hostname -s)"
conf="$dir/slurm.conf"

stop() {
  for p in slurmd slurmctld; do
    [ -f "$dir/$p.pid" ] && kill "$(cat "$dir/$p.pid")" 2>/dev/null || true
  done
  sleep 1
}

if [ "$mode" = stop ]; then stop; echo "slurm_local: stopped"; exit 0; fi
[ "$mode" = start ] || { echo "slurm_local: start or stop" >&2; exit 2; }
command -v slurmctld >/dev/null || { echo "slurm_local: slurmctld missing (apt-get install slurm-wlm munge)" >&2; exit 2; }
stop
mkdir -p "$dir/state" "$dir/spool" "$dir/log"
cpus="$(nproc)"
mem_mb="$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)"
cat > "$conf" <<CONF
# Written by scripts/slurm_local.sh: one node, one partition.
ClusterName=inspectmap
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=6817
SlurmdPort=6818
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=main Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
# munge (authentication between the daemons and the commands).
if ! pgrep -x munged >/dev/null; then
  mkdir -p /run/munge && chown munge:munge /run/munge
  su -s /bin/sh munge -c /usr/sbin/munged 2>/dev/null || /usr/sbin/munged --force
fi
export SLURM_CONF="$conf"
slurmctld -f "$conf"
slurmd -f "$conf"
for _ in $(seq 1 60); do
  if scontrol ping >/dev/null 2>&1 && sinfo -h -o %T 2>/dev/null | grep -q idle; then
    echo "slurm_local: running ($host, $cpus CPUs, $mem_mb MB); export SLURM_CONF=$conf"
    exit 0
  fi
  sleep 1
done
echo "slurm_local: the node did not become idle; see $dir/log/" >&2
sinfo >&2 || true
exit 1
