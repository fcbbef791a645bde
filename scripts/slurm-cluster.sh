#!/usr/bin/env bash
# A one-node Slurm cluster in a folder, for scripts/test-slurm.sh: `start DIR` writes DIR/slurm.conf
# (state, spool, logs and pid files under DIR; nothing in /etc is read or changed), starts munged
# as the munge user with a key generated into DIR, then slurmctld and slurmd, and waits until the
# node is idle; `stop DIR` stops the three daemons by their pid files and waits until each is gone.
# Use with `export SLURM_CONF=DIR/slurm.conf`. Needs root and Debian's slurm-wlm and munge.
set -euo pipefail

cmd="${1:?usage: slurm-cluster.sh start|stop DIR}"
dir="${2:?usage: slurm-cluster.sh start|stop DIR}"
export SLURM_CONF="$dir/slurm.conf"

pid_of() { [ -s "$1" ] && cat "$1" || true; }

stop_one() {
  local name="$1" pidfile="$2" pid
  pid="$(pid_of "$pidfile")"
  [ -n "$pid" ] || return 0
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 1 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    if kill -0 "$pid" 2>/dev/null; then
      echo "slurm-cluster: $name ($pid) ignored SIGTERM for 10 s; killing it" >&2
      kill -9 "$pid" 2>/dev/null || true
      sleep 0.2
    fi
  fi
  if kill -0 "$pid" 2>/dev/null; then
    echo "slurm-cluster: $name ($pid) is still running" >&2
    return 1
  fi
}

case "$cmd" in
start)
  host="$(hostname -s)"
  cpus="$(nproc)"
  mkdir -p "$dir"/{state,spool,log,munge}
  chmod 0755 "$dir"  # munged, as the munge user, must reach its folder inside
  chown munge:munge "$dir/munge"
  chmod 0700 "$dir/munge"
  # A fresh key for this cluster only.
  dd if=/dev/urandom bs=1 count=1024 of="$dir/munge/munge.key" status=none
  chown munge:munge "$dir/munge/munge.key"
  chmod 0400 "$dir/munge/munge.key"
  cat >"$SLURM_CONF" <<CONF
# A one-node cluster for covey's Slurm test (scripts/test-slurm.sh).
ClusterName=covey-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobRequeue=1
MinJobAge=3600
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=${COVEY_SLURMCTLD_PORT:-16817}
SlurmdPort=${COVEY_SLURMD_PORT:-16818}
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  runuser -u munge -- munged --key-file="$dir/munge/munge.key" \
    --socket="$dir/munge/munge.socket" --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" --force
  slurmctld -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF"
  for _ in $(seq 1 120); do
    state="$(sinfo -h -N -o '%T' 2>/dev/null | head -1 || true)"
    case "$state" in idle*) exit 0 ;; esac
    sleep 0.5
  done
  echo "slurm-cluster: the node did not come up idle in 60 s (state: '${state:-none}'); logs:" >&2
  tail -n 20 "$dir"/log/*.log "$dir/munge/munged.log" >&2 || true
  exit 1
  ;;
stop)
  status=0
  stop_one slurmd "$dir/slurmd.pid" || status=1
  stop_one slurmctld "$dir/slurmctld.pid" || status=1
  stop_one munged "$dir/munge/munged.pid" || status=1
  exit "$status"
  ;;
*)
  echo "usage: slurm-cluster.sh start|stop DIR" >&2
  exit 2
  ;;
esac
