#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for CI and for trying `--agents slurm:N`:
#   tools/slurm/local_cluster.sh start   installs slurmctld, slurmd, slurm-client, munge (apt),
#                                        writes a config, starts munged, slurmctld and slurmd
#   tools/slurm/local_cluster.sh stop    stops the daemons by PID
# Facts from these machines: NodeName and SlurmctldHost must equal `hostname -s` (with
# NodeAddr=127.0.0.1), the node line comes from `slurmd -C`, proctrack/linuxproc and
# task/none, SlurmUser=root, OverSubscribe=FORCE so long-lived agents share 2 CPUs.
set -euo pipefail
state=/tmp/brickcast-slurm
conf=/etc/slurm/slurm.conf

start() {
  local missing=()
  for p in slurmctld slurmd slurm-client munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  local host; host=$(hostname -s)
  mkdir -p "$state"/{spool,ctld} /etc/slurm /var/log/slurm /run/munge
  chown munge:munge /run/munge
  [ -f /etc/munge/munge.key ] || { /usr/sbin/mungekey --create 2>/dev/null || dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null; }
  chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key
  local node; node=$(slurmd -C | head -n 1 | sed "s/^NodeName=[^ ]*/NodeName=$host NodeAddr=127.0.0.1/")
  cat > "$conf" <<CONF
ClusterName=brickcast
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
ReturnToService=2
$node State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
CONF
  if ! pgrep -x munged >/dev/null; then
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid
  fi
  slurmctld
  slurmd
  for _ in $(seq 1 50); do
    if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
      echo "slurm: one-node cluster up on $host"
      return 0
    fi
    sleep 0.2
  done
  echo "slurm: the node did not come up; logs in $state" >&2
  sinfo >&2 || true
  return 1
}

stop() {
  for f in "$state/slurmd.pid" "$state/slurmctld.pid" /run/munge/munged.pid; do
    [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null || true
  done
  return 0
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
