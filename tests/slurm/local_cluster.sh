#!/usr/bin/env bash
# A single-node Slurm cluster of this machine's own, for tests: munged with a key of its own,
# slurmctld and slurmd on loopback ports, every file in one folder, no cgroups
# (proctrack/linuxproc, task/none). Source it, then:
#   cluster_start DIR CPUS    starts it; exports SLURM_CONF; returns once the node is idle
#   cluster_stop              ends its daemons (also on the caller's EXIT if it traps it)
cluster_start() {
  cluster_dir=$1
  local cpus=$2 port
  mkdir -p "$cluster_dir/state" "$cluster_dir/spool"
  # Ports from the folder's inode, away from the drone buses' (7667 and up).
  port=$(( 20000 + $(stat -c %i "$cluster_dir") % 20000 ))
  dd if=/dev/urandom of="$cluster_dir/munge.key" bs=1024 count=1 status=none
  chmod 600 "$cluster_dir/munge.key"
  munged --force --key-file="$cluster_dir/munge.key" --socket="$cluster_dir/munge.socket" \
    --pid-file="$cluster_dir/munged.pid" --log-file="$cluster_dir/munged.log" \
    --seed-file="$cluster_dir/munge.seed"
  cat > "$cluster_dir/slurm.conf" <<CONF
ClusterName=mpcdetest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$cluster_dir/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$cluster_dir/state
SlurmdSpoolDir=$cluster_dir/spool
SlurmctldPidFile=$cluster_dir/slurmctld.pid
SlurmdPidFile=$cluster_dir/slurmd.pid
SlurmctldLogFile=$cluster_dir/slurmctld.log
SlurmdLogFile=$cluster_dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=mpcdenode NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$cluster_dir/slurm.conf
  slurmctld -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF" -N mpcdenode
  local i
  for i in $(seq 1 100); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -q '^idle'; then return 0; fi
    sleep 0.2
  done
  echo "local_cluster: the node did not become idle; logs in $cluster_dir" >&2
  tail -5 "$cluster_dir"/slurmctld.log "$cluster_dir"/slurmd.log >&2 || true
  return 1
}

cluster_stop() {
  [ -n "${cluster_dir:-}" ] || return 0
  local f
  for f in slurmd slurmctld munged; do
    [ -f "$cluster_dir/$f.pid" ] && kill "$(cat "$cluster_dir/$f.pid")" 2>/dev/null || true
  done
  sleep 0.5
}
