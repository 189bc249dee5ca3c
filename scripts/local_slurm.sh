#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for trying `hocc run --executor slurm` and for the
# tests (tests/eval/slurm_cluster.h): munged, slurmctld and slurmd (Debian's munge and slurm-wlm,
# installed by scripts/setup.sh) with key, state, spool, logs and sockets in DIR, on ports the
# kernel says are free. No systemd: proctrack/linuxproc, task/none, no accounting.
#
#   bash scripts/local_slurm.sh start DIR   # then: export SLURM_CONF=DIR/slurm.conf
#   bash scripts/local_slurm.sh stop DIR    # stops the daemons by pid and removes DIR
set -euo pipefail

usage() { echo "usage: local_slurm.sh start|stop DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
cmd=$1
dir=$(realpath -m "$2")

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

case "$cmd" in
start)
  for b in munged slurmctld slurmd sinfo; do
    command -v "$b" >/dev/null || { echo "local_slurm.sh: $b not found (bash scripts/setup.sh installs Slurm)" >&2; exit 2; }
  done
  if [ -e "$dir" ] && [ -n "$(ls -A "$dir")" ]; then echo "local_slurm.sh: $dir is not empty" >&2; exit 2; fi
  mkdir -p "$dir"/state "$dir"/spool "$dir"/log
  chmod 700 "$dir"
  head -c 128 /dev/urandom > "$dir/munge.key"
  chmod 400 "$dir/munge.key"
  munged --force --socket="$dir/munge.sock" --key-file="$dir/munge.key" --pid-file="$dir/munged.pid" \
    --log-file="$dir/log/munged.log" --seed-file="$dir/munged.seed"
  ctld_port=$(free_port)
  d_port=$(free_port)
  while [ "$d_port" = "$ctld_port" ]; do d_port=$(free_port); done
  user=$(id -un)
  cpus=$(nproc)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 3 / 4 ))
  cat > "$dir/slurm.conf" <<EOF
ClusterName=hocclocal
SlurmctldHost=localhost
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.sock
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=localhost NodeHostname=localhost CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  slurmctld -f "$dir/slurm.conf"
  slurmd -f "$dir/slurm.conf" -N localhost
  export SLURM_CONF="$dir/slurm.conf"
  for _ in $(seq 100); do  # up to 20 s for the node to register
    if [ "$(sinfo -h -o %t 2>/dev/null)" = idle ]; then echo "$dir/slurm.conf"; exit 0; fi
    sleep 0.2
  done
  echo "local_slurm.sh: the node did not become idle; see $dir/log/slurmctld.log" >&2
  exit 1
  ;;
stop)
  for p in slurmd slurmctld munged; do
    f="$dir/$p.pid"
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  done
  rm -rf "$dir"
  ;;
*) usage ;;
esac
